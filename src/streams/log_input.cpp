#include "contactfuse/streams/log_input.hpp"

#include <sys/stat.h>

#include <iostream>
#include <vector>

#include "streams/log_input_impl.hpp"

namespace contactfuse {
namespace {

/// The whole of a stream, for a .cfl log that cannot be mapped (a pipe, standard input).
std::vector<std::byte> read_all(std::istream& in, const std::string& name) {
  std::vector<std::byte> bytes;
  char block[1 << 16];
  while (in.read(block, sizeof block) || in.gcount() > 0) {
    const auto* p = reinterpret_cast<const std::byte*>(block);
    bytes.insert(bytes.end(), p, p + in.gcount());
  }
  if (in.bad()) throw InputError(name + ": read error");
  return bytes;
}

bool regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

const char* to_string(LogContent content) { return content == LogContent::kClouds ? "hypothesis-cloud log" : "sensor log"; }

LogInput::LogInput(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LogInput::~LogInput() = default;
LogInput::LogInput(LogInput&&) noexcept = default;
LogInput& LogInput::operator=(LogInput&&) noexcept = default;

LogInput LogInput::open(const std::string& path, std::size_t max_record_bytes) {
  auto impl = std::make_unique<Impl>();
  impl->name = path == "-" ? "<stdin>" : path;
  impl->max_record_bytes = max_record_bytes;
  std::istream* in = &std::cin;
  if (path != "-") {
    impl->file.open(path, std::ios::binary);
    if (!impl->file) throw InputError("cannot open input '" + path + "'");
    in = &impl->file;
  }
  // One byte decides, read from the stream itself: a pipe cannot be opened twice to look first.
  // A JSON Lines log cannot start with 0x89 (a UTF-8 continuation byte).
  try {
    if (in->peek() == cfl::kMagic[0]) {
      if (path != "-" && regular_file(path)) {
        impl->file.close();
        impl->cfl.emplace(cfl::Reader::open(path, max_record_bytes));
      } else {
        impl->cfl.emplace(cfl::Reader::from_bytes(read_all(*in, impl->name), impl->name, max_record_bytes));
      }
    } else {
      impl->text = in;
    }
  } catch (const cfl::OpenError& e) {
    throw InputError(e.what());
  } catch (const std::ios_base::failure&) {  // a directory, on some libstdc++ versions
    throw InputError("cannot read input '" + path + "'");
  }
  return LogInput(std::move(impl));
}

const std::string& LogInput::name() const { return impl_->name; }
LogFormat LogInput::format() const { return impl_->cfl ? LogFormat::kCfl : LogFormat::kJsonl; }
LogContent LogInput::cfl_content() const {
  return impl_->cfl && impl_->cfl->content() == cfl::Content::kSensors ? LogContent::kSensors : LogContent::kClouds;
}
bool LogInput::read_failed() const { return impl_->text != nullptr && impl_->text->bad(); }

}  // namespace contactfuse
