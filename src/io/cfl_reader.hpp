// Reading a .cfl log chunk by chunk from a file, from a stream (standard input, a pipe) or from bytes
// in memory. A file or a stream is read one chunk at a time into a buffer the size of the largest
// chunk handed out (a chunk over the limit is checked in blocks and skipped), so a log of any length
// takes bounded memory; a stored cloud's columns reach the integrator as they lie in that buffer
// (cfl_records.hpp), a zstd chunk is unpacked into another.
//
//   cfl::Reader log = cfl::Reader::open("clouds.cfl", max_chunk_bytes);   throws OpenError
//   cfl::Chunk chunk;
//   while (log.next(chunk)) use(chunk.kind, chunk.payload);   valid until the next call
//   if (log.damage()) report(*log.damage());                  "byte O, chunk N: why; K bytes not read"
//
// Every chunk is checked before it is handed out: a complete header, a known codec, a payload inside
// the file, its checksum, zero padding, a zstd frame within zstd's bound. The first chunk that fails ends the reading (its lengths
// cannot be trusted, so nothing after it can be found) and damage() says where, so a truncated or
// corrupted log is processed up to the damage and the rest is never skipped silently. A whole chunk
// whose record is over the limit is handed out with an empty payload and its raw_bytes, for the caller
// to reject unread (as a text log's over-long line), and reading goes on.
//
// A file is read, not memory-mapped: a mapped file cut short by another process ends the process with
// SIGBUS when a missing page is touched, and reading measured faster and smaller on the logs of
// docs/formats.md. A file is read ahead in 256 KiB blocks (a payload larger than that straight into
// its buffer), up to the size it had when opened: bytes appended to it are not read, and one cut
// short while it is read is damage where reading finds its end ("the file ended at or before byte E
// while it was read, short of the A bytes it had when opened"). A cut in bytes already read ahead is
// not seen (a log of up to a block is read whole at the first chunk): LogInput::changed_while_read
// is what tells a caller that the file changed.
// Thread-safety: one reader, one thread at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "contactfuse/core/errors.hpp"
#include "io/cfl_format.hpp"

namespace contactfuse::cfl {

/// The file cannot be used at all: not readable, not a .cfl file, a newer version. (A damaged or cut
/// off file header is damage: the reader opens, reads no chunk, and says so in damage().)
class OpenError : public Error {
 public:
  using Error::Error;
};

struct Chunk {
  ChunkKind kind = ChunkKind::kSources;  ///< as stored: may be a kind this reader does not know
  std::uint64_t number = 0;  ///< 1-based, in file order
  std::uint64_t offset = 0;  ///< byte offset of its chunk header in the file
  std::span<const std::byte> payload;  ///< unpacked; 8-byte aligned; empty when over the limit
  std::uint64_t raw_bytes = 0;  ///< the record's size: > the limit means rejected unread
};

class Reader {
 public:
  /// Opens a regular file and reads it as next() asks. Throws OpenError naming the path and the reason.
  static Reader open(const std::string& path, std::size_t max_chunk_bytes);
  /// Reads `in` chunk by chunk as next() asks; `in` must outlive the reader. `file_bytes`: the size of
  /// the regular file `in` reads (no more is read, and a file that ends before it was cut while it
  /// was read; read ahead in blocks of `read_ahead_bytes`), or nothing for a pipe. Throws OpenError.
  static Reader from_stream(std::istream& in, const std::string& name, std::size_t max_chunk_bytes,
                            std::optional<std::uint64_t> file_bytes = std::nullopt,
                            std::size_t read_ahead_bytes = kReadAheadBytes);
  /// A file's read-ahead block.
  static constexpr std::size_t kReadAheadBytes = std::size_t{256} << 10;
  /// The .cfl log `in` reads (opened from `path`, "-" for standard input), with the file's size when
  /// `path` is a regular file. Throws OpenError.
  static Reader open_as(std::istream& in, const std::string& path, const std::string& name,
                        std::size_t max_chunk_bytes);
  /// Reads from `bytes` (e.g. all of standard input); `name` is used in messages.
  static Reader from_bytes(std::vector<std::byte> bytes, const std::string& name, std::size_t max_chunk_bytes);
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;

  /// What the file header says; meaningless when the header is damaged (damage() before any next()).
  [[nodiscard]] Content content() const { return content_; }
  /// True when the file header itself is damaged: no chunk can be read.
  [[nodiscard]] bool header_damaged() const { return header_damaged_; }
  /// True when reading a stream failed (an I/O error, not damage: damage() says where it stopped).
  [[nodiscard]] bool read_failed() const { return read_failed_; }

  /// The next chunk; false at the end of the file or at damage (then damage() is set).
  bool next(Chunk& out);
  /// Where and why reading stopped early, or nothing.
  [[nodiscard]] const std::optional<std::string>& damage() const { return damage_; }

 private:
  Reader(std::vector<std::byte> owned, const std::string& name, std::size_t max_chunk_bytes);
  bool fail(std::uint64_t number, std::uint64_t offset, std::string why);
  /// `why` of a truncated chunk, or the cut that made it when the file ended before its size at open.
  [[nodiscard]] std::string truncated(std::string why) const;
  /// next() of a file or a stream: the chunk read in, with the checks a chunk in memory gets.
  bool next_streamed(Chunk& out);
  /// The checked chunk handed out: its payload as stored, or unpacked (zstd), or empty over the limit.
  bool hand_out(Chunk& out, std::uint64_t number, std::uint64_t at, std::uint32_t kind, std::uint32_t codec,
                std::uint64_t stored, std::uint64_t raw, const std::byte* payload);
  /// Up to `n` bytes of the stream into `to`, a file's through the read-ahead block; how many there
  /// were before its end (or a read error).
  std::size_t read_stream(std::byte* to, std::size_t n);
  /// read_stream without the read-ahead, not past file_bytes_.
  std::size_t read_from_stream(std::byte* to, std::size_t n);

  std::vector<std::byte> owned_;
  std::unique_ptr<std::istream> own_stream_;  // open(): the file it reads
  std::istream* stream_ = nullptr;  // from_stream: read as next() asks
  std::optional<std::uint64_t> file_bytes_;  // a file's size when opened: read no further
  std::uint64_t streamed_ = 0;  // bytes read from the stream, its file header included
  bool file_cut_ = false;  // the file ended before file_bytes_
  std::vector<std::byte> ahead_;  // a file's bytes read ahead, from ahead_at_ on
  std::size_t ahead_at_ = 0;
  std::size_t read_ahead_bytes_ = kReadAheadBytes;
  std::vector<std::uint64_t> window_;  // a streamed chunk's payload, 8-byte aligned
  bool read_failed_ = false;
  std::span<const std::byte> data_;
  std::string name_;
  std::size_t max_chunk_bytes_;
  Content content_ = Content::kClouds;
  std::uint64_t position_ = kFileHeaderBytes, number_ = 0;
  std::vector<std::uint64_t> unpacked_;  // zstd payloads, 8-byte aligned
  void* zstd_ = nullptr;  // ZSTD_DCtx, made on the first compressed chunk
  std::optional<std::string> damage_;
  bool header_damaged_ = false;
};

}  // namespace contactfuse::cfl
