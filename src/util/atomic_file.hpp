// A file that appears whole or not at all: written as PATH.partial-PID in the same folder and renamed
// onto PATH by commit(), so a run killed (or failing) half-way never leaves a file that looks
// complete, and an earlier PATH stays until the new one is whole. Destroyed uncommitted, it removes
// the partial file. For files a verb writes by name (experiment tables, figures, hypothesis spaces);
// the CLI's -o has its own OutputFile, which also handles devices and pipes.
//
//   AtomicFile<OutputError> f(path);  f.stream() << text;  f.commit();   throws Error naming `what` and path
//   write_file_atomically<OutputError>(path, text, "table");
//   AtomicFile<OutputError> f(path); tree.write(f.partial()); f.commit();   a library that writes by name
// Error is the caller's exception type (util sits below core and its errors).
// Thread-safety: one object, one thread.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace contactfuse {

template <class Error>
class AtomicFile {
 public:
  explicit AtomicFile(std::string path, std::string what = "file")
      : path_(std::move(path)), partial_(path_ + ".partial-" + std::to_string(::getpid())), what_(std::move(what)) {}
  ~AtomicFile() {
    if (committed_) return;
    if (stream_.is_open()) stream_.close();
    std::error_code ignored;
    std::filesystem::remove(partial_, ignored);
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// The stream onto the partial file, opened at first use. Throws OutputError when it cannot be.
  std::ofstream& stream() {
    if (!stream_.is_open()) {
      stream_.open(partial_, std::ios::binary | std::ios::trunc);
      if (!stream_) throw Error("cannot write " + what_ + " '" + path_ + "'");
    }
    return stream_;
  }
  /// The partial file's name, for a library that writes a file by name.
  [[nodiscard]] const std::string& partial() const { return partial_; }

  /// Closes and renames into place. Throws OutputError when the data or the rename failed.
  void commit() {
    if (stream_.is_open()) {
      stream_.close();
      if (!stream_) throw Error("writing " + what_ + " '" + path_ + "' failed");
    }
    std::error_code error;
    std::filesystem::rename(partial_, path_, error);
    if (error) throw Error("cannot write " + what_ + " '" + path_ + "': " + error.message());
    committed_ = true;
  }

 private:
  std::string path_, partial_, what_;
  std::ofstream stream_;
  bool committed_ = false;
};

template <class Error>
void write_file_atomically(const std::string& path, const std::string& text, const std::string& what) {
  AtomicFile<Error> f(path, what);
  f.stream() << text;
  f.commit();
}

}  // namespace contactfuse
