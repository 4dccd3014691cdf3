// What a LogInput holds (contactfuse/streams/log_input.hpp): a .cfl reader, or a text stream.
#pragma once

#include <sys/stat.h>

#include <fstream>
#include <istream>
#include <memory>
#include <streambuf>
#include <optional>
#include <string>

#include "contactfuse/streams/log_input.hpp"
#include "io/cfl_reader.hpp"

namespace contactfuse {

/// Serves `prefix` (bytes already taken from `rest` to look at them), then the rest of `rest`.
class PrefixedBuffer : public std::streambuf {
 public:
  PrefixedBuffer(std::string prefix, std::streambuf* rest) : prefix_(std::move(prefix)), rest_(rest) {
    setg(prefix_.data(), prefix_.data(), prefix_.data() + prefix_.size());
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const std::streamsize n = rest_->sgetn(buffer_, sizeof buffer_);
    if (n <= 0) return traits_type::eof();
    setg(buffer_, buffer_, buffer_ + n);
    return traits_type::to_int_type(*gptr());
  }

 private:
  std::string prefix_;
  std::streambuf* rest_;
  char buffer_[1 << 16];
};

struct LogInput::Impl {
  std::string name;
  std::size_t max_record_bytes = kDefaultMaxRecordBytes;
  std::optional<cfl::Reader> cfl;  ///< a .cfl log
  std::ifstream file;  ///< a JSON Lines file
  std::istream* text = nullptr;  ///< the JSON Lines stream: &file or &std::cin
  std::string bag_path;  ///< a ROS bag: opened by its reader (rosbag needs the path)
  std::unique_ptr<PrefixedBuffer> prefixed;  ///< standard input that began with '#', looked at
  std::unique_ptr<std::istream> prefixed_stream;
  /// A named regular file as it was when opened (changed_while_read() compares): device, inode, size
  /// and modification time; `watched` false for standard input, pipes and devices.
  bool watched = false;
  struct stat opened {};
};

}  // namespace contactfuse
