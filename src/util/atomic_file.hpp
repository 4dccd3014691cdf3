// A WholeFile (whole_file.hpp) that throws: for the files a verb or a library writes by name
// (experiment tables, figures, logs, hypothesis spaces), where a failure is an exception.
//
//   AtomicFile<OutputError> f(path, "table");  f.stream() << text;  f.commit();   throws Error naming `what` and path
//   write_file_atomically<OutputError>(path, text, "table");
//   AtomicFile<OutputError> f(path); tree.write(f.partial()); f.commit();   a library that writes by name
// Error is the caller's exception type (util sits below core and its errors).
// Thread-safety: one object, one thread.
#pragma once

#include <string>

#include "util/whole_file.hpp"

namespace contactfuse {

template <class Error>
class AtomicFile {
 public:
  /// Creates the partial file. Throws Error ("cannot write WHAT 'PATH': why") when it cannot be.
  explicit AtomicFile(std::string path, std::string what = "file") : path_(std::move(path)), what_(std::move(what)) {
    if (const auto why = file_.open(path_)) throw Error("cannot write " + what_ + " '" + path_ + "': " + *why);
  }

  [[nodiscard]] std::ofstream& stream() { return file_.stream(); }
  /// The partial file's name, for a library that writes a file by name.
  [[nodiscard]] const std::string& partial() const { return file_.partial(); }

  /// Closes and renames into place. Throws Error when the data or the rename failed.
  void commit() {
    if (const auto why = file_.commit()) throw Error("cannot write " + what_ + " '" + path_ + "': " + *why);
  }

 private:
  std::string path_, what_;
  WholeFile file_;
};

template <class Error>
void write_file_atomically(const std::string& path, const std::string& text, const std::string& what) {
  AtomicFile<Error> f(path, what);
  f.stream() << text;
  f.commit();
}

}  // namespace contactfuse
