#include "util/whole_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace contactfuse {
namespace {

/// fsync of `path` (a file, or a folder with O_DIRECTORY): the reason when it fails.
std::optional<std::string> sync_to_disk(const std::string& path, int flags, const char* what) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return std::string("cannot open ") + what + " '" + path + "' to flush it: " + std::strerror(errno);
  const int rc = ::fsync(fd);
  const int fsync_errno = errno;
  ::close(fd);
  if (rc != 0 && fsync_errno != EINVAL && fsync_errno != EROFS)  // EINVAL/EROFS: nothing to flush there
    return std::string("cannot flush ") + what + " '" + path + "' to disk: " + std::strerror(fsync_errno);
  return std::nullopt;
}

}  // namespace

std::string write_failure_reason(const std::string& path) {
  std::string folder = std::filesystem::path(path).parent_path().string();
  struct statvfs fs {};
  if (::statvfs(folder.empty() ? "." : folder.c_str(), &fs) != 0) return "";
  if ((fs.f_flag & ST_RDONLY) != 0) return ": Read-only file system";
  // Root may write into the blocks reserved for it (f_bfree); everyone else only into f_bavail.
  if ((::geteuid() == 0 ? fs.f_bfree : fs.f_bavail) == 0) return ": No space left on device (its file system is full)";
  return "";
}

WholeFile::~WholeFile() {
  if (committed_ || partial_.empty() || partial_ == path_) return;
  if (stream_.is_open()) stream_.close();
  std::error_code ignored;
  std::filesystem::remove(partial_, ignored);  // not committed: nothing that looks complete stays
}

std::optional<std::string> WholeFile::open(const std::string& output, std::ios::openmode mode) {
  path_ = partial_ = output;
  const bool alias = output.rfind("/dev/", 0) == 0 || output.rfind("/proc/", 0) == 0;
  struct stat link {
  }, st{};
  const bool present = ::lstat(output.c_str(), &link) == 0;
  bool aside = !alias && (!present || S_ISREG(link.st_mode));
  if (!alias && present && S_ISLNK(link.st_mode) && ::stat(output.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
    std::error_code error;
    const std::string target = std::filesystem::canonical(output, error).string();
    if (!error && !target.empty()) path_ = target, aside = true;
  }
  if (aside) {
    const std::string stem = path_ + ".partial-" + std::to_string(::getpid());
    for (int k = 0;; ++k) {
      partial_ = k == 0 ? stem : stem + "-" + std::to_string(k);
      const int fd = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
      if (fd >= 0) {
        ::close(fd);
        break;
      }
      if (errno != EEXIST || k > 100) {
        const std::string why =
            "cannot create '" + partial_ + "' to write output '" + output + "': " + std::strerror(errno);
        partial_.clear();
        return why;
      }
    }
  }
  // In place, nothing is truncated: /dev/stdout reopened with O_TRUNC would empty a file the shell
  // opened for appending (>>); a device or pipe has nothing to truncate.
  stream_.open(partial_, mode | std::ios::out | (aside ? std::ios::trunc : std::ios::app));
  if (!stream_) {
    if (partial_ != path_) ::unlink(partial_.c_str());
    partial_.clear();
    return "cannot open output '" + output + "' for writing";
  }
  return std::nullopt;
}

std::optional<std::string> WholeFile::commit() {
  if (partial_.empty() || committed_) return std::nullopt;
  if (stream_.is_open()) {  // closed already when another library wrote the partial file by name
    stream_.close();
    if (!stream_) return "write error on '" + path_ + "' (closing it)" + write_failure_reason(partial_);
  }
  if (partial_ == path_) {  // written in place (a device, a pipe, a descriptor alias)
    committed_ = true;
    return std::nullopt;
  }
  // The destination is checked again: only a regular file, or nothing, is ever replaced.
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    committed_ = true;  // keeps the partial file, which the message names
    return "'" + path_ + "' is no longer a regular file; the output is left in '" + partial_ + "'";
  }
  // On disk before it takes the name: a crash or power loss after the rename must not leave a complete-
  // looking file with nothing in it (ext4 and XFS may order the rename before the data).
  if (auto why = sync_to_disk(partial_, O_RDONLY, "output")) return why;
  std::error_code error;
  std::filesystem::rename(partial_, path_, error);
  if (error) {
    std::string why = "cannot rename '" + partial_ + "' to '" + path_ + "': " + error.message();
    std::error_code kept;
    std::filesystem::remove(partial_, kept);
    if (kept)  // a folder made read-only refuses this too
      why += "; '" + partial_ + "' stays (it cannot be removed either: " + kept.message() +
             "; run --resume removes a batch's)";
    committed_ = true;  // nothing more to try
    return why;
  }
  committed_ = true;
  // And the rename itself, through the folder's entry (its failure leaves the file whole: not an error).
  const std::string folder = std::filesystem::path(path_).parent_path().string();
  (void)sync_to_disk(folder.empty() ? "." : folder, O_RDONLY | O_DIRECTORY, "folder");
  return std::nullopt;
}

}  // namespace contactfuse
