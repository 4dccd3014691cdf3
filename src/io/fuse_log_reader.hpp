// A `fuse` log read record by record, in either format (JSON Lines or .cfl, told by its first bytes),
// for the front ends that hand records out one at a time (the C API's cf_log_next, the Python module's
// read_log). JSON Lines: blank lines are skipped, a record longer than the limit is refused unparsed,
// and a bad record throws InputError("PATH:LINE: reason"), after which next() reads on. .cfl: a bad
// chunk throws InputError("PATH: chunk N (byte O): reason") and next() reads on; damage throws
// InputError("PATH: byte O, chunk N: why") once, and the log ends there. The `fuse` job itself
// streams through the record loop (streams/record_loop.hpp).
//
// Thread-safety: one reader, one thread at a time.
#pragma once

#include <cstddef>
#include <fstream>
#include <optional>
#include <string>

#include "contactfuse/core/errors.hpp"
#include "io/cfl_reader.hpp"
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

  /// Throws ReadError when the file cannot be opened, or is a .cfl log of a newer version or of
  /// sensor records.
  FuseLogReader(const std::string& path, std::size_t max_record_bytes);
  // Its .cfl reader reads through file_: moved, it would read a stream that is gone.
  FuseLogReader(const FuseLogReader&) = delete;
  FuseLogReader& operator=(const FuseLogReader&) = delete;

  /// The next record into `out`, whose cloud views the reader's memory (a .cfl log's chunk, or the
  /// record parsed from text) until the next call; false at the end. Throws InputError for a bad
  /// record (skipped: the next call reads on) or damage, and ReadError when reading fails.
  bool next(FuseRecordView& out);
  /// The 1-based line (JSON Lines) or chunk (.cfl) of the last record.
  [[nodiscard]] std::size_t line() const { return line_number_; }
  [[nodiscard]] bool is_cfl() const { return cfl_.has_value(); }

 private:
  bool next_text(FuseRecordView& out);
  bool next_chunk(FuseRecordView& out);

  std::string path_;
  std::size_t max_record_bytes_;
  std::ifstream file_;
  std::optional<LineReader> reader_;
  std::optional<cfl::Reader> cfl_;
  bool damage_reported_ = false;
  FuseRecordParser parser_;
  FuseRecord record_;
  std::string line_;
  std::size_t line_number_ = 0;
};

}  // namespace contactfuse
