// A `fuse` log read record by record, for the front ends that hand records out one at a time (the C
// API's cf_log_next, the Python module's read_log): blank lines are skipped, a record longer than
// the limit is refused unparsed, and a bad record throws InputError("PATH:LINE: reason"), after which
// next() reads on. The `fuse` job itself streams through the record loop (streams/record_loop.hpp).
//
// Thread-safety: one reader, one thread at a time.
#pragma once

#include <cstddef>
#include <fstream>
#include <string>

#include "contactfuse/core/errors.hpp"
#include "io/fuse_log.hpp"
#include "io/fuse_record_parser.hpp"
#include "io/line_reader.hpp"

namespace contactfuse {

class FuseLogReader {
 public:
  /// The file cannot be read (any more): not a bad record, so the caller can tell the two apart.
  class ReadError : public Error {
   public:
    using Error::Error;
  };

  /// Throws ReadError when the file cannot be opened.
  FuseLogReader(const std::string& path, std::size_t max_record_bytes);

  /// The next record into `out` (its 1-based line in line()); false at the end. Throws InputError for
  /// a bad record (skipped: the next call reads on) and ReadError when reading fails.
  bool next(FuseRecord& out);
  [[nodiscard]] std::size_t line() const { return line_number_; }

 private:
  std::string path_;
  std::size_t max_record_bytes_;
  std::ifstream file_;
  LineReader reader_;
  FuseRecordParser parser_;
  std::string line_;
  std::size_t line_number_ = 0;
};

}  // namespace contactfuse
