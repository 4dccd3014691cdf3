#include "io/fuse_log_reader.hpp"

namespace contactfuse {

FuseLogReader::FuseLogReader(const std::string& path, std::size_t max_record_bytes)
    : path_(path), max_record_bytes_(max_record_bytes), file_(path, std::ios::binary), reader_(file_, max_record_bytes) {
  if (!file_) throw ReadError(path + ": cannot open for reading");
}

bool FuseLogReader::next(FuseRecord& out) {
  std::size_t length = 0;
  for (;;) {
    if (!reader_.next(line_, length)) {
      if (file_.bad()) throw ReadError(path_ + ":" + std::to_string(line_number_ + 1) + ": read error");
      return false;
    }
    ++line_number_;
    if (length > max_record_bytes_ || !blank_line(line_)) break;  // blank lines are not records
  }
  const std::string where = path_ + ":" + std::to_string(line_number_) + ": ";
  if (length > max_record_bytes_)  // only its first bytes were kept: never parsed
    throw InputError(where + "record is " + std::to_string(length) + " bytes; the limit is " + std::to_string(max_record_bytes_));
  try {
    parser_.parse(line_, out);
  } catch (const InputError& e) {
    throw InputError(where + e.what());
  }
  return true;
}

}  // namespace contactfuse
