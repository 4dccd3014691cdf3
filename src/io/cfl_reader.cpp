#include "io/cfl_reader.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <istream>
#include <optional>
#include <utility>

#include <xxhash.h>
#include <zstd.h>

namespace contactfuse::cfl {

namespace {

std::string hex(std::uint64_t v) {
  char text[24];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

/// The file header's checks. Throws OpenError for a file that is not .cfl or that this reader does
/// not read (another version, content or header size, with a header whose checksum holds); returns
/// why the header is damaged (cut off, checksum), or nothing.
std::optional<std::string> check_file_header(std::span<const std::byte> data, const std::string& name,
                                             Content& content) {
  const std::size_t head = std::min(data.size(), sizeof kMagic);
  if (head == 0 || std::memcmp(data.data(), kMagic, head) != 0)
    throw OpenError(name + ": not a .cfl file (its first bytes are not the .cfl magic)");
  if (data.size() < kFileHeaderBytes)
    return "the file header is cut off: " + std::to_string(data.size()) + " of " + std::to_string(kFileHeaderBytes) +
           " bytes";
  const auto major = load<std::uint16_t>(data.data() + 8), minor = load<std::uint16_t>(data.data() + 10);
  const std::string version = std::to_string(major) + "." + std::to_string(minor);
  // The checksum first, so that a flipped bit reads as damage; the version decides only a header that
  // holds together (bytes 0-31 keep their meaning in every version).
  if (XXH3_64bits(data.data(), 24) != load<std::uint64_t>(data.data() + 24))
    return "the file header is damaged (checksum mismatch; it says format version " + version + ")";
  // A newer minor version may add chunk kinds; this reader would have to skip them, and it skips nothing.
  if (major != kVersionMajor || minor > kVersionMinor)
    throw OpenError(name + ": written in .cfl format version " + version + "; this contactfuse reads version " +
                    std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) +
                    (major > kVersionMajor || (major == kVersionMajor && minor > kVersionMinor)
                         ? " (a newer contactfuse wrote it)"
                         : ""));
  const auto stored = load<std::uint32_t>(data.data() + 12);
  if (stored != static_cast<std::uint32_t>(Content::kClouds) && stored != static_cast<std::uint32_t>(Content::kSensors))
    throw OpenError(name + ": unknown .cfl content " + std::to_string(stored) +
                    " (1: hypothesis clouds, 2: sensor records)");
  if (load<std::uint32_t>(data.data() + 16) != kFileHeaderBytes || load<std::uint32_t>(data.data() + 20) != 0)
    throw OpenError(
        name +
        ": the .cfl file header has a size other than 32 or non-zero reserved bytes, which version 1.0 does not");
  content = static_cast<Content>(stored);
  return std::nullopt;
}

/// A chunk header's fields (docs/formats.md, "Binary logs").
struct ChunkHead {
  std::uint32_t kind, codec;
  std::uint64_t stored, raw, checksum;
};

ChunkHead parse_chunk_head(const std::byte* head) {
  return {load<std::uint32_t>(head), load<std::uint32_t>(head + 4), load<std::uint64_t>(head + 8),
          load<std::uint64_t>(head + 16), load<std::uint64_t>(head + 24)};
}

/// What is wrong with the header's codec and sizes on their own, or nothing.
std::optional<std::string> chunk_head_problem(const ChunkHead& h) {
  if (h.codec != static_cast<std::uint32_t>(Codec::kStored) && h.codec != static_cast<std::uint32_t>(Codec::kZstd))
    return "unknown codec " + std::to_string(h.codec) + " in the chunk header (damaged?)";
  if (h.codec == static_cast<std::uint32_t>(Codec::kStored) && h.raw != h.stored)
    return std::string("a stored chunk whose two sizes differ (damaged)");
  // The writer's one zstd frame is never larger than zstd's bound for its content; a larger one is
  // damage, found before its bytes are read (a stream cannot read up to 2^64 of them to find out).
  if (h.codec == static_cast<std::uint32_t>(Codec::kZstd) && h.raw <= std::uint64_t{1} << 48 &&
      h.stored > ZSTD_compressBound(static_cast<std::size_t>(h.raw)))
    return "a zstd frame of " + std::to_string(h.stored) + " bytes for " + std::to_string(h.raw) +
           " bytes of content, more than zstd ever makes (damaged)";
  return std::nullopt;
}

std::string checksum_mismatch(std::uint64_t stored, std::uint64_t computed) {
  return "checksum mismatch (stored " + hex(stored) + ", computed " + hex(computed) + "): the chunk is damaged";
}

}  // namespace

const char* to_string(Content content) { return content == Content::kClouds ? "hypothesis-cloud log" : "sensor log"; }

Reader::Reader(std::vector<std::byte> owned, const std::string& name, std::size_t max_chunk_bytes)
    : owned_(std::move(owned)), data_(owned_), name_(name), max_chunk_bytes_(max_chunk_bytes) {
  if (auto damage = check_file_header(data_, name_, content_)) {
    damage_ = "byte 0, the file header: " + *damage + "; none of the file's " + std::to_string(data_.size()) +
              " bytes were read";
    header_damaged_ = true;
    position_ = data_.size();
  }
}

Reader::~Reader() { ZSTD_freeDCtx(static_cast<ZSTD_DCtx*>(zstd_)); }
Reader::Reader(Reader&& other) noexcept { *this = std::move(other); }
Reader& Reader::operator=(Reader&& other) noexcept {
  if (this == &other) return *this;
  ZSTD_freeDCtx(static_cast<ZSTD_DCtx*>(zstd_));
  owned_ = std::move(other.owned_);
  own_stream_ = std::move(other.own_stream_);
  stream_ = std::exchange(other.stream_, nullptr);
  file_bytes_ = other.file_bytes_, streamed_ = other.streamed_, file_cut_ = other.file_cut_;
  ahead_ = std::move(other.ahead_), ahead_at_ = other.ahead_at_, read_ahead_bytes_ = other.read_ahead_bytes_;
  read_failed_ = other.read_failed_;
  window_ = std::move(other.window_);
  data_ = other.data_;  // a vector's buffer moves with it, so the span stays valid
  name_ = std::move(other.name_);
  max_chunk_bytes_ = other.max_chunk_bytes_;
  content_ = other.content_;
  position_ = other.position_, number_ = other.number_;
  header_damaged_ = other.header_damaged_;
  unpacked_ = std::move(other.unpacked_);
  zstd_ = std::exchange(other.zstd_, nullptr);
  damage_ = std::move(other.damage_);
  return *this;
}

Reader Reader::open(const std::string& path, std::size_t max_chunk_bytes) {
  // Asked before opening: opening a FIFO for reading would wait for a writer.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw OpenError(path + ": cannot open for reading: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    throw OpenError(path + ": not a regular file; a .cfl log is read from a file (or from standard input with -)");
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file) throw OpenError(path + ": cannot open for reading: " + std::strerror(errno));
  Reader reader = from_stream(*file, path, max_chunk_bytes, static_cast<std::uint64_t>(st.st_size));
  reader.own_stream_ = std::move(file);  // the stream moves with its pointer: stream_ stays valid
  return reader;
}

Reader Reader::from_stream(std::istream& in, const std::string& name, std::size_t max_chunk_bytes,
                           std::optional<std::uint64_t> file_bytes, std::size_t read_ahead_bytes) {
  // The file header alone first: the chunks are read as next() asks for them.
  std::vector<std::byte> header(
      static_cast<std::size_t>(std::min<std::uint64_t>(kFileHeaderBytes, file_bytes.value_or(kFileHeaderBytes))));
  in.read(reinterpret_cast<char*>(header.data()), static_cast<std::streamsize>(header.size()));
  if (in.bad()) throw OpenError(name + ": read error");
  header.resize(static_cast<std::size_t>(in.gcount()));
  const bool whole = header.size() == kFileHeaderBytes;
  const std::uint64_t got = header.size();
  Reader reader(std::move(header), name, max_chunk_bytes);
  reader.file_bytes_ = file_bytes, reader.streamed_ = got,
  reader.read_ahead_bytes_ = std::max<std::size_t>(1, read_ahead_bytes);
  if (whole && !reader.header_damaged_) reader.stream_ = &in;
  if (whole && reader.header_damaged_ && reader.damage_) {  // what follows the header was not looked at
    const std::string file_said = "; none of the file's 32 bytes were read";
    if (const auto at = reader.damage_->rfind(file_said); at != std::string::npos)
      reader.damage_->replace(at, file_said.size(),
                              file_bytes ? "; none of the file's " + std::to_string(*file_bytes) + " bytes were read"
                                         : std::string("; none of the stream was read"));
  }
  return reader;
}

std::size_t Reader::read_from_stream(std::byte* to, std::size_t n) {
  if (file_bytes_) n = static_cast<std::size_t>(std::min<std::uint64_t>(n, *file_bytes_ - streamed_));
  stream_->read(reinterpret_cast<char*>(to), static_cast<std::streamsize>(n));
  const auto got = static_cast<std::size_t>(stream_->gcount());
  streamed_ += got;
  // Short of the size the file had when opened: another process cut it (or rewrote it) meanwhile.
  if (file_bytes_ && got < n && !stream_->bad()) file_cut_ = true;
  return got;
}

std::size_t Reader::read_stream(std::byte* to, std::size_t n) {
  // A pipe is read for what the chunk needs and no more: a read ahead would wait for bytes a live
  // writer has not sent yet.
  if (!file_bytes_) return read_from_stream(to, n);
  // A file is read ahead in large blocks: a chunk's few bytes at a time would cost a system call each
  // (2.5x the time of BM_ParseLog_CflFile on its small chunks).
  std::size_t done = 0;
  while (done < n) {
    if (ahead_at_ == ahead_.size()) {
      if (n - done >= read_ahead_bytes_) {  // a long read goes straight where it is wanted
        const std::size_t got = read_from_stream(to + done, n - done);
        done += got;
        break;
      }
      // No larger than what is left of the file: a small log takes a small block.
      ahead_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(read_ahead_bytes_, *file_bytes_ - streamed_)));
      ahead_.resize(read_from_stream(ahead_.data(), ahead_.size()));
      ahead_at_ = 0;
      if (ahead_.empty()) break;
    }
    const std::size_t take = std::min(n - done, ahead_.size() - ahead_at_);
    std::memcpy(to + done, ahead_.data() + ahead_at_, take);
    ahead_at_ += take, done += take;
  }
  return done;
}

Reader Reader::open_as(std::istream& in, const std::string& path, const std::string& name,
                       std::size_t max_chunk_bytes) {
  struct stat st {};
  if (path != "-" && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode))
    return from_stream(in, name, max_chunk_bytes, static_cast<std::uint64_t>(st.st_size));
  return from_stream(in, name, max_chunk_bytes);
}

Reader Reader::from_bytes(std::vector<std::byte> bytes, const std::string& name, std::size_t max_chunk_bytes) {
  return Reader(std::move(bytes), name, max_chunk_bytes);
}

std::string Reader::truncated(std::string why) const {
  // Reading ahead finds the end where the cut left it, or past it when the cut fell in bytes already
  // read: at or before streamed_.
  if (!file_cut_) return why;
  return "the file ended at or before byte " + std::to_string(streamed_) + " while it was read, short of the " +
         std::to_string(*file_bytes_) + " bytes it had when opened (cut or rewritten by another process)";
}

bool Reader::fail(std::uint64_t number, std::uint64_t offset, std::string why) {
  // A pipe's length is not known, and is not read to find out: it may never end.
  std::string rest;
  if (stream_ && !file_bytes_)
    rest = "; the rest of the stream was not read";
  else {
    const std::uint64_t size = file_bytes_.value_or(data_.size());
    rest = "; the last " + std::to_string(size - std::min(offset, size)) +
           (file_cut_ ? " of the " + std::to_string(size) + " bytes the file had when opened were not read"
                      : " bytes of the file were not read");
  }
  damage_ = "byte " + std::to_string(offset) + ", chunk " + std::to_string(number) + ": " + why + rest;
  if (stream_) stream_ = nullptr;  // nothing more is read
  position_ = data_.size();
  return false;
}

bool Reader::next(Chunk& out) {
  if (stream_) return next_streamed(out);
  if (damage_ || position_ >= data_.size()) return false;
  const std::uint64_t at = position_, number = number_ + 1;
  const std::uint64_t left = data_.size() - at;
  if (left < kChunkHeaderBytes)
    return fail(number, at,
                "truncated: " + std::to_string(left) + " bytes where a " + std::to_string(kChunkHeaderBytes) +
                    "-byte chunk header was due");
  const std::byte* head = data_.data() + at;
  const ChunkHead h = parse_chunk_head(head);
  const std::uint64_t stored = h.stored;
  if (const auto problem = chunk_head_problem(h)) return fail(number, at, *problem);
  if (stored > left - kChunkHeaderBytes)
    return fail(number, at,
                "truncated: the chunk needs " + std::to_string(stored) + " payload bytes, " +
                    std::to_string(left - kChunkHeaderBytes) + " remain");
  const std::byte* payload = head + kChunkHeaderBytes;
  const std::uint64_t want = XXH3_64bits_withSeed(payload, stored, XXH3_64bits(head, 24));
  if (want != h.checksum) return fail(number, at, checksum_mismatch(h.checksum, want));
  const std::uint64_t end = std::min<std::uint64_t>(at + kChunkHeaderBytes + padded(stored), data_.size());
  for (const std::byte* p = payload + stored; p < data_.data() + end; ++p)
    if (*p != std::byte{0}) return fail(number, at, "non-zero padding after the payload (damaged)");
  if (at + kChunkHeaderBytes + padded(stored) > data_.size())
    return fail(number, at, "truncated in the chunk's padding");

  return hand_out(out, number, at, h.kind, h.codec, stored, h.raw, payload);
}

bool Reader::hand_out(Chunk& out, std::uint64_t number, std::uint64_t at, std::uint32_t kind, std::uint32_t codec,
                      std::uint64_t stored, std::uint64_t raw, const std::byte* payload) {
  out.kind = static_cast<ChunkKind>(kind);
  out.number = number;
  out.offset = at;
  out.raw_bytes = raw;
  position_ = at + kChunkHeaderBytes + padded(stored);
  number_ = number;
  if (raw > max_chunk_bytes_) {  // a whole chunk, only too big: the caller rejects it unread, as a long line
    out.payload = {};
    return true;
  }
  if (codec == static_cast<std::uint32_t>(Codec::kStored)) {
    out.payload = {payload, stored};
    return true;
  }
  if (zstd_ == nullptr && (zstd_ = ZSTD_createDCtx()) == nullptr) throw std::bad_alloc();
  const unsigned long long size = ZSTD_getFrameContentSize(payload, stored);
  if (size != raw) return fail(number, at, "the zstd frame does not declare the chunk's size " + std::to_string(raw));
  try {
    unpacked_.resize(raw / 8 + 1);
  } catch (const std::bad_alloc&) {
    return fail(number, at, "out of memory unpacking the chunk's " + std::to_string(raw) + " bytes");
  }
  const std::size_t got = ZSTD_decompressDCtx(static_cast<ZSTD_DCtx*>(zstd_), unpacked_.data(), raw, payload, stored);
  if (ZSTD_isError(got) || got != raw)
    return fail(number, at, std::string("zstd: ") + (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short output"));
  out.payload = {reinterpret_cast<const std::byte*>(unpacked_.data()), raw};
  return true;
}

bool Reader::next_streamed(Chunk& out) {
  // The checks of next() in its order, on bytes read in: a chunk header, its payload (into the window
  // when it is handed out, else hashed block by block and dropped), its padding.
  const std::uint64_t at = position_, number = number_ + 1;
  std::byte head[kChunkHeaderBytes];
  const std::size_t got = read_stream(head, sizeof head);
  if (got == 0 && !stream_->bad() && !file_cut_) {
    stream_ = nullptr;  // the end, between chunks: a whole log
    return false;
  }
  if (stream_->bad()) {
    read_failed_ = true;
    return fail(number, at, "read error");
  }
  if (got < kChunkHeaderBytes)
    return fail(number, at,
                truncated("truncated: " + std::to_string(got) + " bytes where a " + std::to_string(kChunkHeaderBytes) +
                          "-byte chunk header was due"));
  const ChunkHead h = parse_chunk_head(head);
  const std::uint64_t stored = h.stored, raw = h.raw;
  if (const auto problem = chunk_head_problem(h)) return fail(number, at, *problem);
  // Kept whole only when it is handed out (within the limit: a zstd frame of such a chunk is within
  // zstd's bound of it, chunk_head_problem); otherwise checked in blocks and dropped.
  const bool keep = raw <= max_chunk_bytes_;
  XXH3_state_t* state = XXH3_createState();
  if (state == nullptr) throw std::bad_alloc();
  (void)XXH3_64bits_reset_withSeed(state, XXH3_64bits(head, 24));
  std::uint64_t read = 0;
  std::byte block[1 << 16];
  if (keep && file_bytes_ && stored <= *file_bytes_ - std::min(*file_bytes_, at + kChunkHeaderBytes)) {
    // A file that holds the whole payload: read at once, past the read-ahead when it is larger.
    if (window_.size() * 8 < stored) window_.resize(stored / 8 + 1);
    read = read_stream(reinterpret_cast<std::byte*>(window_.data()), stored);
    (void)XXH3_64bits_update(state, window_.data(), read);
  }
  while (read < stored) {
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(stored - read, sizeof block));
    // The window grows with the bytes that arrive, not with what a header claims.
    if (keep && window_.size() * 8 < read + want) window_.resize((read + want) / 8 + 1);
    std::byte* to = keep ? reinterpret_cast<std::byte*>(window_.data()) + read : block;
    const std::size_t n = read_stream(to, want);
    (void)XXH3_64bits_update(state, to, n);
    read += n;
    if (n < want) break;
  }
  const std::uint64_t want = XXH3_64bits_digest(state);
  XXH3_freeState(state);
  if (stream_->bad()) {
    read_failed_ = true;
    return fail(number, at, "read error");
  }
  if (read < stored)
    return fail(number, at,
                truncated("truncated: the chunk needs " + std::to_string(stored) + " payload bytes, " +
                          std::to_string(read) + " remain"));
  if (want != h.checksum) return fail(number, at, checksum_mismatch(h.checksum, want));
  std::byte padding[kAlignment];
  const std::size_t pad = padded(stored) - stored, pad_got = read_stream(padding, pad);
  for (std::size_t i = 0; i < pad_got; ++i)
    if (padding[i] != std::byte{0}) return fail(number, at, "non-zero padding after the payload (damaged)");
  if (pad_got < pad) return fail(number, at, truncated("truncated in the chunk's padding"));

  return hand_out(out, number, at, h.kind, h.codec, stored, raw, reinterpret_cast<const std::byte*>(window_.data()));
}

}  // namespace contactfuse::cfl
