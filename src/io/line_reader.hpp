// Bounded line reading for the JSON Lines streams (fuse, generate, run). Thread-safety: one reader a
// stream, not shared.
#pragma once

#include <algorithm>
#include <cstring>
#include <istream>
#include <string>
#include <vector>

namespace contactfuse {

/// Lines from a stream, read in large chunks (memchr for the newline, not a call per byte), with a
/// bound: a line longer than `limit` bytes is consumed up to its newline but only its first `limit`
/// bytes are kept, so a huge or unterminated record cannot exhaust memory.
class LineReader {
 public:
  LineReader(std::istream& in, std::size_t limit) : in_(in), limit_(limit), buffer_(std::size_t{1} << 20) {}

  /// False at end of input with nothing read, and on a read error (the stream's badbit is then set).
  /// `length` is the full length of the line without its newline and without a final '\r'.
  bool next(std::string& line, std::size_t& length) {
    line.clear();
    length = 0;
    last_ = '\0';
    bool any = false;
    for (;;) {
      // A read error cuts the line it is in: that is no record (the caller reports the error after the
      // last whole one), so it is not handed on to be refused as malformed.
      if (pos_ == end_ && !refill()) return any && !in_.bad() && finish(line, length);
      any = true;
      const char* begin = buffer_.data() + pos_;
      const std::size_t available = end_ - pos_;
      const void* newline = std::memchr(begin, '\n', available);
      const std::size_t take =
          newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - begin) : available;
      if (line.size() < limit_ + 1) line.append(begin, std::min(take, limit_ + 1 - line.size()));  // + room for '\r'
      if (take > 0) last_ = begin[take - 1];
      length += take;
      pos_ += take;
      if (newline) {
        ++pos_;
        return finish(line, length);
      }
    }
  }

 private:
  // Takes what the stream holds without waiting for more, and blocks only when it holds nothing: a
  // live producer on a pipe gets each frame as soon as its record is complete.
  bool refill() {
    pos_ = end_ = 0;
    std::streambuf* buf = in_.rdbuf();
    try {
      if (buf->in_avail() <= 0) {
        const int c = buf->sbumpc();  // waits for the next bytes (or end of input)
        if (c == std::char_traits<char>::eof()) {
          in_.setstate(std::ios::eofbit);
          return false;
        }
        buffer_[end_++] = static_cast<char>(c);
      }
      end_ += static_cast<std::size_t>(
          buf->sgetn(buffer_.data() + end_,
                     std::min<std::streamsize>(buf->in_avail(), static_cast<std::streamsize>(buffer_.size() - end_))));
    } catch (const std::ios_base::failure&) {  // e.g. reading a directory: a read error, not a crash
      in_.setstate(std::ios::badbit);
      return false;
    }
    return true;
  }

  /// A final '\r' (CRLF input) is not part of the record and does not count toward the limit.
  bool finish(std::string& line, std::size_t& length) {
    if (last_ == '\r') {
      --length;
      if (line.size() > length) line.resize(length);
    }
    if (line.size() > limit_) line.resize(limit_);
    return true;
  }

  std::istream& in_;
  std::size_t limit_;
  std::vector<char> buffer_;
  std::size_t pos_ = 0, end_ = 0;
  char last_ = '\0';  // last byte of the current line
};

inline bool blank_line(const std::string& line) { return line.find_first_not_of(" \t\r") == std::string::npos; }

}  // namespace contactfuse
