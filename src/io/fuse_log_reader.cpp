#include "io/fuse_log_reader.hpp"

#include "io/cfl_records.hpp"

namespace contactfuse {

FuseLogReader::FuseLogReader(const std::string& path, std::size_t max_record_bytes)
    : path_(path), max_record_bytes_(max_record_bytes), file_(path, std::ios::binary) {
  if (!file_) throw ReadError(path + ": cannot open for reading");
  if (file_.peek() == cfl::kMagic[0]) {  // a .cfl log: read through file_, a file or a pipe
    try {
      cfl_.emplace(cfl::Reader::open_as(file_, path, path, max_record_bytes));
    } catch (const cfl::OpenError& e) {
      throw ReadError(e.what());
    }
    if (!cfl_->header_damaged() && cfl_->content() != cfl::Content::kClouds)
      throw ReadError(path + ": a .cfl " + cfl::to_string(cfl_->content()) + ", not a hypothesis-cloud log");
    return;
  }
  file_.clear();
  reader_.emplace(file_, max_record_bytes);
}

bool FuseLogReader::next(FuseRecordView& out) { return cfl_ ? next_chunk(out) : next_text(out); }

bool FuseLogReader::next_chunk(FuseRecordView& out) {
  cfl::Chunk chunk;
  if (!cfl_->next(chunk)) {
    if (cfl_->damage() && !damage_reported_) {
      damage_reported_ = true;
      throw InputError(path_ + ": " + *cfl_->damage());
    }
    return false;
  }
  line_number_ = chunk.number;
  try {
    if (chunk.raw_bytes > max_record_bytes_)
      throw InputError("record is " + std::to_string(chunk.raw_bytes) + " bytes; the limit is " +
                       std::to_string(max_record_bytes_));
    cfl::decode_fuse_chunk(chunk, out);
  } catch (const InputError& e) {
    throw InputError(path_ + ": chunk " + std::to_string(chunk.number) + " (byte " + std::to_string(chunk.offset) +
                     "): " + e.what());
  }
  return true;
}

bool FuseLogReader::next_text(FuseRecordView& out) {
  std::size_t length = 0;
  for (;;) {
    if (!reader_->next(line_, length)) {
      if (file_.bad()) throw ReadError(path_ + ":" + std::to_string(line_number_ + 1) + ": read error");
      return false;
    }
    ++line_number_;
    if (length > max_record_bytes_ || !blank_line(line_)) break;  // blank lines are not records
  }
  const std::string where = path_ + ":" + std::to_string(line_number_) + ": ";
  if (length > max_record_bytes_)  // only its first bytes were kept: never parsed
    throw InputError(where + "record is " + std::to_string(length) + " bytes; the limit is " +
                     std::to_string(max_record_bytes_));
  try {
    parser_.parse(line_, record_);
  } catch (const InputError& e) {
    throw InputError(where + e.what());
  }
  out.kind = record_.kind;
  if (record_.kind == FuseRecord::Kind::kHeader) out.sources = record_.sources;
  out.cloud = record_.cloud;
  return true;
}

}  // namespace contactfuse
