// The one whole-or-nothing output of the project: a file that appears complete or not at all.
//
//   WholeFile f;
//   if (auto why = f.open(path)) fail(*why);     PATH.partial-PID[-K], created in PATH's folder
//   f.stream() << text;                           or a library writes f.partial() by name
//   if (auto why = f.commit()) fail(*why);        closed, checked and renamed onto PATH
//
// A run killed or failing half-way never leaves a file that looks complete, and an earlier PATH stays
// until the new one is whole (commit() flushes the file to disk with fsync before the rename, and the
// folder after it, so that a power loss cannot either): destroyed uncommitted, the object removes its partial file. The partial
// name is fresh and created with O_EXCL and no symlink followed, so a name planted in a shared folder
// cannot redirect the write. An output that is not a regular file (/dev/null, a FIFO, anything under
// /dev or /proc, a dangling symlink) is written in place; through a symlink to a regular file, the
// target is replaced and the link stays a link. The CLI's -o, the batch's frames and summary files,
// --bag-out and the files verbs write by name (AtomicFile, atomic_file.hpp) all use it.
// Thread-safety: one object, one thread.
#pragma once

#include <fstream>
#include <optional>
#include <string>

namespace contactfuse {

/// Why writing under `path` may have failed, as the file system says now: ": No space left on device
/// (its file system is full)" or ": Read-only file system", else empty. For messages about a stream
/// whose write failed (an ofstream keeps no errno).
[[nodiscard]] std::string write_failure_reason(const std::string& path);

class WholeFile {
 public:
  WholeFile() = default;
  ~WholeFile();
  WholeFile(const WholeFile&) = delete;
  WholeFile& operator=(const WholeFile&) = delete;

  /// Opens `path` for writing as above (the stream is opened with `mode` | out). Returns the reason
  /// when it cannot be, and leaves the object closed.
  [[nodiscard]] std::optional<std::string> open(const std::string& path,
                                                std::ios::openmode mode = std::ios::out | std::ios::binary);
  /// Closes the stream and renames the partial file into place; returns the reason when the data, the
  /// close or the rename failed (the partial file is then removed, or kept and named when the
  /// destination stopped being a regular file). Nothing to do for an object never opened.
  [[nodiscard]] std::optional<std::string> commit();

  [[nodiscard]] bool is_open() const { return !partial_.empty(); }
  [[nodiscard]] std::ofstream& stream() { return stream_; }
  /// The destination (a symlink's target), and the name it is written under until commit().
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& partial() const { return partial_; }

 private:
  std::ofstream stream_;
  std::string path_, partial_;
  bool committed_ = false;
};

}  // namespace contactfuse
