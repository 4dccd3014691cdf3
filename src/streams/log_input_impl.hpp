// What a LogInput holds (contactfuse/streams/log_input.hpp): a .cfl reader, or a text stream.
#pragma once

#include <fstream>
#include <istream>
#include <optional>
#include <string>

#include "contactfuse/streams/log_input.hpp"
#include "io/cfl_reader.hpp"

namespace contactfuse {

struct LogInput::Impl {
  std::string name;
  std::size_t max_record_bytes = kDefaultMaxRecordBytes;
  std::optional<cfl::Reader> cfl;  ///< a .cfl log
  std::ifstream file;              ///< a JSON Lines file
  std::istream* text = nullptr;    ///< the JSON Lines stream: &file or &std::cin
  std::string bag_path;            ///< a ROS bag: opened by its reader (rosbag needs the path)
};

}  // namespace contactfuse
