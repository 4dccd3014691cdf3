#include "contactfuse/streams/log_input.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <iostream>

#include "contactfuse/ros/bag_topics.hpp"
#include "streams/log_input_impl.hpp"

namespace contactfuse {
namespace {

/// A device other than a terminal or /dev/null (/dev/zero, /dev/urandom, a disk) is an endless or
/// unbounded stream, not a log: reading it would never end. Files, pipes, sockets, terminals and
/// /dev/null (an empty log) are read. Decided from stat(), without opening anything but a character
/// device (to ask whether it is a terminal): opening a FIFO to look at it would wake its writer early.
void refuse_devices(const struct stat& st, int fd, const std::string& path, const std::string& name) {
  if (S_ISBLK(st.st_mode))
    throw InputError("input '" + name + "' is a device, not a log: give a file, a pipe or - for standard input");
  if (!S_ISCHR(st.st_mode)) return;
  struct stat null {};
  if (::stat("/dev/null", &null) == 0 && S_ISCHR(null.st_mode) && null.st_rdev == st.st_rdev) return;  // empty: fine
  bool terminal = false;
  if (fd >= 0) {
    terminal = isatty(fd) != 0;
  } else if (const int probe = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC); probe >= 0) {
    terminal = isatty(probe) != 0;
    ::close(probe);
  }
  if (!terminal)
    throw InputError("input '" + name + "' is a device, not a log: give a file, a pipe or - for standard input");
}

}  // namespace

const char* to_string(LogContent content) {
  return content == LogContent::kClouds ? "hypothesis-cloud log" : "sensor log";
}

LogInput::LogInput(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LogInput::~LogInput() = default;
LogInput::LogInput(LogInput&&) noexcept = default;
LogInput& LogInput::operator=(LogInput&&) noexcept = default;

LogInput LogInput::open(const std::string& path, std::size_t max_record_bytes) {
  auto impl = std::make_unique<Impl>();
  impl->name = path == "-" ? "<stdin>" : path;
  impl->max_record_bytes = max_record_bytes;
  std::istream* in = &std::cin;
  struct stat st {};
  if (path == "-") {
    if (::fstat(STDIN_FILENO, &st) == 0) refuse_devices(st, STDIN_FILENO, path, "<stdin>");
    // A ROS bag is opened by name (its index is at its end): on a pipe it is refused, not read as
    // text. Only a first '#' (which no JSON record and no .cfl log starts with) is looked into, and
    // what was read to look is served again.
    if (std::cin.peek() == '#') {
      static constexpr char kBag[] = "#ROSBAG V";
      std::string head(sizeof kBag - 1, '\0');
      std::cin.read(head.data(), static_cast<std::streamsize>(head.size()));
      head.resize(static_cast<std::size_t>(std::cin.gcount()));
      if (head == kBag)
        throw InputError("standard input is a ROS bag: give it as a file (rosbag reads a bag's index at its end)");
      std::cin.clear();
      impl->prefixed = std::make_unique<PrefixedBuffer>(std::move(head), std::cin.rdbuf());
      impl->prefixed_stream = std::make_unique<std::istream>(impl->prefixed.get());
      in = impl->prefixed_stream.get();
    }
  } else {
    if (::stat(path.c_str(), &st) == 0) refuse_devices(st, -1, path, path);
    impl->watched = S_ISREG(st.st_mode), impl->opened = st;
    if (is_ros_bag(path)) {  // rosbag opens it by name: its index is at the end
      impl->bag_path = path;
      return LogInput(std::move(impl));
    }
    impl->file.open(path, std::ios::binary);
    if (!impl->file) throw InputError("cannot open input '" + path + "'");
    in = &impl->file;
  }
  // One byte decides, read from the stream itself: a pipe cannot be opened twice to look first.
  // A JSON Lines log cannot start with 0x89 (a UTF-8 continuation byte).
  try {
    if (in->peek() == cfl::kMagic[0]) {
      // A regular file is read up to the size it had when it was opened (stat above, the one that
      // changed_while_read compares with).
      impl->cfl.emplace(impl->watched ? cfl::Reader::from_stream(*in, impl->name, max_record_bytes,
                                                                 static_cast<std::uint64_t>(impl->opened.st_size))
                                      : cfl::Reader::from_stream(*in, impl->name, max_record_bytes));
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
LogFormat LogInput::format() const {
  if (!impl_->bag_path.empty()) return LogFormat::kRosBag;
  return impl_->cfl ? LogFormat::kCfl : LogFormat::kJsonl;
}
LogContent LogInput::cfl_content() const {
  return impl_->cfl && impl_->cfl->content() == cfl::Content::kSensors ? LogContent::kSensors : LogContent::kClouds;
}
bool LogInput::read_failed() const {
  return (impl_->text != nullptr && impl_->text->bad()) || (impl_->cfl && impl_->cfl->read_failed());
}

std::optional<std::string> LogInput::changed_while_read() const {
  if (!impl_->watched) return std::nullopt;
  const struct stat& was = impl_->opened;
  struct stat now {};
  if (::stat(impl_->name.c_str(), &now) != 0) return "'" + impl_->name + "' was removed or renamed while it was read";
  if (now.st_dev != was.st_dev || now.st_ino != was.st_ino)
    return "'" + impl_->name + "' was replaced by another file while it was read";
  if (now.st_size != was.st_size || now.st_mtim.tv_sec != was.st_mtim.tv_sec ||
      now.st_mtim.tv_nsec != was.st_mtim.tv_nsec)
    return "'" + impl_->name + "' changed while it was read (" + std::to_string(was.st_size) + " bytes when opened, " +
           std::to_string(now.st_size) + " at the end): its frames would mix two versions of it; run it again once " +
           "it is complete";
  return std::nullopt;
}

}  // namespace contactfuse
