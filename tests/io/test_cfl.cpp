// The .cfl format: records written and read back bit for bit (stored and zstd), clouds used in place
// in the chunk read, a file read as its bytes are, damage found at the chunk where it is with everything before it intact, newer
// versions refused, malformed payloads rejected with a reason, value trees lossless.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>
#include <xxhash.h>

#include "io/cfl_reader.hpp"
#include "io/cfl_records.hpp"
#include "io/cfl_value.hpp"
#include "io/cfl_writer.hpp"

namespace contactfuse {
namespace {

namespace fs = std::filesystem;
using cfl::Chunk;
using cfl::Reader;

constexpr std::size_t kLimit = std::size_t{64} << 20;

HypothesisCloud random_cloud(std::mt19937_64& rng, int k) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  HypothesisCloud c;
  c.source = "source_" + std::to_string(k % 3);
  c.t_s = 0.01 * k;
  c.type = static_cast<HypothesisType>(k % 3);
  c.replace = k % 4 == 1;
  const int n = static_cast<int>(rng() % 50);
  for (int i = 0; i < n; ++i) {
    if (k % 2)
      c.push_back(u(rng), u(rng), u(rng), 0.5 * (u(rng) + 1), u(rng), u(rng), u(rng));
    else
      c.push_back(u(rng), u(rng), u(rng), 0.5 * (u(rng) + 1));
  }
  if (n > 2) c.x_m[1] = -0.0, c.y_m[2] = std::numeric_limits<double>::denorm_min();  // sign and subnormals kept
  return c;
}

std::vector<std::uint64_t> bits(std::span<const double> v) {
  std::vector<std::uint64_t> out;
  for (double x : v) out.push_back(std::bit_cast<std::uint64_t>(x));
  return out;
}

void expect_same(const HypothesisCloud& want, const HypothesisCloudView& got) {
  EXPECT_EQ(got.source, want.source);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(got.t_s), std::bit_cast<std::uint64_t>(want.t_s));
  EXPECT_EQ(got.type, want.type);
  EXPECT_EQ(got.replace, want.replace);
  EXPECT_EQ(bits(got.x_m), bits(want.x_m));
  EXPECT_EQ(bits(got.y_m), bits(want.y_m));
  EXPECT_EQ(bits(got.z_m), bits(want.z_m));
  EXPECT_EQ(bits(got.likelihood), bits(want.likelihood));
  EXPECT_EQ(bits(got.fx_n), bits(want.fx_n));
  EXPECT_EQ(bits(got.fz_n), bits(want.fz_n));
}

/// A log of a header, 40 clouds and a detach, written to a string.
std::string write_log(const std::vector<HypothesisCloud>& clouds, int zstd_level) {
  std::ostringstream out;
  cfl::Writer writer(out, cfl::Content::kClouds, {zstd_level});
  EXPECT_TRUE(writer.sources({"source_0", "source_1"}));
  for (const HypothesisCloud& c : clouds) EXPECT_TRUE(writer.cloud(c));
  EXPECT_TRUE(writer.detach("source_1", 9.5));
  return out.str();
}

std::vector<HypothesisCloud> clouds(int n) {
  std::mt19937_64 rng(7);
  std::vector<HypothesisCloud> out;
  for (int k = 0; k < n; ++k) out.push_back(random_cloud(rng, k));
  return out;
}

Reader reader_of(const std::string& bytes) {
  const auto* p = reinterpret_cast<const std::byte*>(bytes.data());
  return Reader::from_bytes(std::vector<std::byte>(p, p + bytes.size()), "log.cfl", kLimit);
}

/// Where each chunk starts, from a clean read.
std::vector<std::uint64_t> chunk_starts(const std::string& bytes) {
  std::vector<std::uint64_t> starts;
  Reader r = reader_of(bytes);
  Chunk c;
  while (r.next(c)) starts.push_back(c.offset);
  return starts;
}

/// Reads every chunk; returns how many decoded.
std::size_t read_all(Reader& r, const std::vector<HypothesisCloud>& want) {
  Chunk chunk;
  FuseRecordView record;
  std::size_t n = 0;
  while (r.next(chunk)) {
    EXPECT_EQ(chunk.number, n + 1);
    cfl::decode_fuse_chunk(chunk, record);
    if (n == 0) {
      EXPECT_EQ(record.kind, FuseRecord::Kind::kHeader);
      EXPECT_EQ(record.sources, (std::vector<std::string>{"source_0", "source_1"}));
    } else if (n <= want.size()) {
      EXPECT_EQ(record.kind, FuseRecord::Kind::kCloud);
      expect_same(want[n - 1], record.cloud);
    } else {
      EXPECT_EQ(record.kind, FuseRecord::Kind::kDetach);
      EXPECT_EQ(record.cloud.source, "source_1");
      EXPECT_EQ(record.cloud.t_s, 9.5);
    }
    ++n;
  }
  return n;
}

TEST(Cfl, RecordsComeBackBitForBitStoredAndCompressed) {
  const auto want = clouds(40);
  for (int level : {0, 3}) {
    const std::string bytes = write_log(want, level);
    Reader r = reader_of(bytes);
    EXPECT_EQ(r.content(), cfl::Content::kClouds);
    EXPECT_EQ(read_all(r, want), want.size() + 2) << "zstd level " << level;
    EXPECT_FALSE(r.damage());
  }
  // The clouds have random doubles: zstd gains little on them, and a chunk it would grow stays stored.
  EXPECT_LE(write_log(want, 3).size(), write_log(want, 0).size());
}

TEST(Cfl, AFileIsReadChunkByChunkWithItsCloudsInPlace) {
  const auto want = clouds(10);
  const fs::path path = fs::temp_directory_path() / "contactfuse_test_in_place.cfl";
  {
    std::ofstream f(path, std::ios::binary);
    f << write_log(want, 0);
  }
  Reader r = Reader::open(path.string(), kLimit);
  EXPECT_EQ(read_all(r, want), want.size() + 2);
  EXPECT_FALSE(r.damage());
  Reader again = Reader::open(path.string(), kLimit);
  Chunk chunk;
  FuseRecordView record;
  while (again.next(chunk)) {
    cfl::decode_fuse_chunk(chunk, record);
    if (record.kind != FuseRecord::Kind::kCloud || record.cloud.size() == 0) continue;
    // The columns are the chunk's payload as read, 8-byte aligned: nothing is copied out of it.
    const auto* x = reinterpret_cast<const std::byte*>(record.cloud.x_m.data());
    EXPECT_GE(x, chunk.payload.data());
    EXPECT_LT(x, chunk.payload.data() + chunk.payload.size());
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(x) % 8, 0u);
  }
  fs::remove(path);
}

TEST(Cfl, AFileCutShortWhileItIsReadIsDamageNotACrash) {
  // Another process truncating a log we read: a mapped file would end the process with SIGBUS at the
  // first missing page; read, it is damage where reading finds the end, named as a cut. The first two
  // cuts lie past what the reader has read ahead (256 KiB blocks), the third inside it.
  const auto want = clouds(2000);
  const fs::path path = fs::temp_directory_path() / "contactfuse_test_cut_while_read.cfl";
  {
    std::ofstream f(path, std::ios::binary);
    f << write_log(want, 0);
  }
  const auto size = fs::file_size(path);
  Reader r = Reader::open(path.string(), kLimit);
  Chunk chunk;
  std::size_t read = 0;
  while (read < 5 && r.next(chunk)) ++read;
  ASSERT_EQ(read, 5u);
  ASSERT_GT(size, 2u << 20);
  const std::uint64_t cut = size / 2;
  fs::resize_file(path, cut);
  while (r.next(chunk)) ++read;
  EXPECT_LT(read, want.size());
  ASSERT_TRUE(r.damage());
  EXPECT_NE(
      r.damage()->find("the file ended at or before byte " + std::to_string(cut) + " while it was read, short of the " +
                       std::to_string(size) + " bytes it had when opened (cut or rewritten by another process)"),
      std::string::npos)
      << *r.damage();
  EXPECT_NE(r.damage()->find(" of the " + std::to_string(size) + " bytes the file had when opened were not read"),
            std::string::npos)
      << *r.damage();
  EXPECT_FALSE(r.next(chunk));  // and it stays stopped
  fs::remove(path);

  // Cut at a chunk's start: still a cut, not the end of a whole log.
  const std::string bytes = write_log(want, 0);
  {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
  }
  Reader at_boundary = Reader::open(path.string(), kLimit);
  ASSERT_TRUE(at_boundary.next(chunk) && at_boundary.next(chunk));
  const std::vector<std::uint64_t> starts = chunk_starts(bytes);
  const std::uint64_t cut_at = *std::lower_bound(starts.begin(), starts.end(), std::uint64_t{1} << 20);
  ASSERT_LT(cut_at, bytes.size());
  fs::resize_file(path, cut_at);
  while (at_boundary.next(chunk)) {
  }
  ASSERT_TRUE(at_boundary.damage());
  EXPECT_NE(at_boundary.damage()->find("byte " + std::to_string(cut_at) + ", chunk "), std::string::npos)
      << *at_boundary.damage();
  EXPECT_NE(
      at_boundary.damage()->find("the file ended at or before byte " + std::to_string(cut_at) + " while it was read"),
      std::string::npos)
      << *at_boundary.damage();
  fs::remove(path);

  // A cut in bytes already read ahead: those chunks are handed out as they were read, and reading
  // stops at the end of the block with the cut named (at or before that byte).
  {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
  }
  Reader inside = Reader::open(path.string(), kLimit);
  ASSERT_TRUE(inside.next(chunk) && inside.next(chunk));
  const std::uint64_t cut_inside = *std::lower_bound(starts.begin(), starts.end(), std::uint64_t{100} << 10);
  fs::resize_file(path, cut_inside);
  std::uint64_t last_offset = 0;
  while (inside.next(chunk)) last_offset = chunk.offset;
  EXPECT_GE(last_offset, cut_inside) << "the chunks read ahead before the cut are handed out";
  ASSERT_TRUE(inside.damage());
  EXPECT_NE(inside.damage()->find("the file ended at or before byte " +
                                  std::to_string(Reader::kReadAheadBytes + cfl::kFileHeaderBytes)),
            std::string::npos)
      << *inside.damage();
  fs::remove(path);
}

TEST(Cfl, BytesAppendedWhileAFileIsReadAreNotRead) {
  const auto want = clouds(20);
  const fs::path path = fs::temp_directory_path() / "contactfuse_test_grown_while_read.cfl";
  const std::string bytes = write_log(want, 0);
  {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
  }
  Reader r = Reader::open(path.string(), kLimit);
  {
    std::ofstream f(path, std::ios::binary | std::ios::app);
    f << std::string(4096, 'x');  // damage, were it read
  }
  EXPECT_EQ(read_all(r, want), want.size() + 2);
  EXPECT_FALSE(r.damage()) << *r.damage();
  fs::remove(path);
}

TEST(Cfl, TruncationAnywhereStopsAtTheChunkItCuts) {
  const auto want = clouds(12);
  const std::string bytes = write_log(want, 0);
  const std::vector<std::uint64_t> starts = chunk_starts(bytes);
  ASSERT_EQ(starts.size(), want.size() + 2);
  for (std::size_t cut = cfl::kFileHeaderBytes; cut < bytes.size(); cut += 97) {
    Reader r = reader_of(bytes.substr(0, cut));
    Chunk chunk;
    std::size_t complete = 0;
    while (r.next(chunk)) ++complete;
    // Every chunk that ends before the cut is read; the one the cut falls in is the damage.
    std::size_t expect = 0;
    while (expect + 1 < starts.size() && starts[expect + 1] <= cut) ++expect;
    if (cut == starts[expect]) {  // a cut on a chunk boundary leaves whole chunks: nothing is damaged
      EXPECT_EQ(complete, expect);
      continue;
    }
    EXPECT_EQ(complete, expect) << "cut at " << cut;
    ASSERT_TRUE(r.damage()) << "cut at " << cut;
    EXPECT_NE(r.damage()->find("byte " + std::to_string(starts[expect]) + ", chunk " + std::to_string(expect + 1) +
                               ": truncated"),
              std::string::npos)
        << *r.damage();
  }
}

TEST(Cfl, AFlippedByteIsFoundInItsChunk) {
  const auto want = clouds(12);
  const std::string bytes = write_log(want, 0);
  const std::vector<std::uint64_t> starts = chunk_starts(bytes);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::string damaged = bytes;
    const std::size_t at = cfl::kFileHeaderBytes + rng() % (bytes.size() - cfl::kFileHeaderBytes);
    damaged[at] = static_cast<char>(damaged[at] ^ (1 << (rng() % 8)));
    Reader r = reader_of(damaged);
    Chunk chunk;
    std::size_t complete = 0;
    while (r.next(chunk)) ++complete;
    const auto hit = static_cast<std::size_t>(std::upper_bound(starts.begin(), starts.end(), at) - starts.begin()) - 1;
    ASSERT_TRUE(r.damage()) << "flip at " << at;
    EXPECT_EQ(complete, hit) << "flip at " << at << ": " << *r.damage();
    EXPECT_NE(r.damage()->find("byte " + std::to_string(starts[hit]) + ", chunk " + std::to_string(hit + 1)),
              std::string::npos)
        << *r.damage();
  }
}

TEST(Cfl, TheFileHeaderIsChecked) {
  const std::string bytes = write_log(clouds(2), 0);
  std::string newer = bytes;
  newer[10] = 1;  // version 1.1, written by a newer writer: the header checksum holds
  const std::uint64_t sum = XXH3_64bits(newer.data(), 24);
  std::memcpy(newer.data() + 24, &sum, sizeof sum);
  try {
    (void)reader_of(newer);
    FAIL() << "a newer version was read";
  } catch (const cfl::OpenError& e) {
    EXPECT_NE(std::string(e.what()).find("version 1.1; this contactfuse reads version 1.0"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)reader_of("{\"t\": 0}\n" + bytes), cfl::OpenError);  // not .cfl
  std::string flipped = bytes;
  flipped[10] = 1;  // the same byte flipped by damage: the checksum says so, and it is damage, not a version
  Reader damaged = reader_of(flipped);
  EXPECT_TRUE(damaged.header_damaged());
  EXPECT_NE(damaged.damage()->find("checksum mismatch; it says format version 1.1"), std::string::npos)
      << *damaged.damage();
  EXPECT_TRUE(reader_of(bytes.substr(0, 5)).header_damaged());  // cut inside the magic
  std::string bad = bytes;
  bad[13] ^= 1;  // content, under the header checksum
  Reader r = reader_of(bad);
  Chunk chunk;
  EXPECT_FALSE(r.next(chunk));
  ASSERT_TRUE(r.damage());
  EXPECT_NE(r.damage()->find("file header is damaged"), std::string::npos);
  Reader cut = reader_of(bytes.substr(0, 20));
  EXPECT_TRUE(cut.header_damaged());
}

TEST(Cfl, AChunkOverTheLimitIsHandedOutUnreadAndReadingGoesOn) {
  const auto want = clouds(6);
  const std::string bytes = write_log(want, 0);
  const auto* p = reinterpret_cast<const std::byte*>(bytes.data());
  Reader r = Reader::from_bytes(std::vector<std::byte>(p, p + bytes.size()), "log.cfl", 64);  // a tiny limit
  Chunk chunk;
  std::size_t over = 0, under = 0;
  while (r.next(chunk)) {
    if (chunk.raw_bytes > 64) {
      EXPECT_TRUE(chunk.payload.empty()) << "chunk " << chunk.number;  // nothing unpacked or decoded for it
      ++over;
    } else {
      EXPECT_EQ(chunk.payload.size(), chunk.raw_bytes);
      ++under;
    }
  }
  EXPECT_FALSE(r.damage()) << *r.damage();  // too big is the record's problem, not the file's
  EXPECT_EQ(over + under, want.size() + 2);
  EXPECT_GE(under, 2u);  // the sources and the detach record are small
  EXPECT_GE(over, 1u);
}

/// What a reader hands out, chunk by chunk, and its damage without the part that says how much was
/// left unread (a stream does not know).
std::vector<std::string> everything_read(Reader r) {
  std::vector<std::string> seen;
  Chunk c;
  while (r.next(c))
    seen.push_back(std::to_string(static_cast<int>(c.kind)) + " " + std::to_string(c.number) + " " +
                   std::to_string(c.offset) + " " + std::to_string(c.raw_bytes) + " " +
                   std::string(reinterpret_cast<const char*>(c.payload.data()), c.payload.size()));
  if (r.damage()) seen.push_back("damage: " + r.damage()->substr(0, r.damage()->find("; the ")));
  if (r.damage() && r.header_damaged()) seen.back() = "damage: " + r.damage()->substr(0, r.damage()->find("; none "));
  return seen;
}

TEST(Cfl, AStreamIsReadChunkByChunkAsTheSameBytesInMemory) {
  // Clean logs stored and compressed, cut every 61 bytes, a byte flipped in 300 places, a tiny limit:
  // the stream reader hands out the same chunks and finds the same damage as the reader of bytes.
  std::vector<std::pair<std::string, std::size_t>> cases;  // bytes, limit
  for (const int level : {0, 3}) {
    const std::string bytes = write_log(clouds(10), level);
    cases.emplace_back(bytes, kLimit);
    cases.emplace_back(bytes, 64);
    for (std::size_t cut = 0; cut < bytes.size(); cut += 61) cases.emplace_back(bytes.substr(0, cut), kLimit);
    std::mt19937 rng(11 + level);
    for (int trial = 0; trial < 150; ++trial) {
      std::string damaged = bytes;
      const std::size_t at = rng() % bytes.size();
      damaged[at] = static_cast<char>(damaged[at] ^ (1 << (rng() % 8)));
      cases.emplace_back(damaged, trial % 5 == 0 ? 64 : kLimit);
    }
  }
  std::size_t damaged_cases = 0;
  for (const auto& [bytes, limit] : cases) {
    if (bytes.empty() || bytes[0] != static_cast<char>(cfl::kMagic[0])) continue;  // not .cfl: refused alike
    const auto* p = reinterpret_cast<const std::byte*>(bytes.data());
    std::vector<std::string> in_memory, streamed;
    try {
      in_memory = everything_read(Reader::from_bytes(std::vector<std::byte>(p, p + bytes.size()), "log.cfl", limit));
    } catch (const cfl::OpenError& e) {
      std::istringstream in(bytes);
      EXPECT_THROW((void)Reader::from_stream(in, "log.cfl", limit), cfl::OpenError) << e.what();
      continue;
    }
    std::istringstream in(bytes);
    streamed = everything_read(Reader::from_stream(in, "log.cfl", limit));
    EXPECT_EQ(streamed, in_memory) << bytes.size() << " bytes, limit " << limit;
    damaged_cases += !in_memory.empty() && in_memory.back().rfind("damage: ", 0) == 0;
  }
  EXPECT_GT(damaged_cases, 200u) << "the cases hold damage of every kind";
}

TEST(Cfl, AFileIsReadAsItsBytesWhateverTheSizeOfItsChunks) {
  // Small chunks served from the reader's read-ahead, and a 670 KB cloud read past it straight into
  // the chunk's buffer, with blocks of 256 KiB (the default), 4 KiB and 61 bytes; clean, cut,
  // flipped: the chunks and the damage, word for word, are those of the same bytes in memory.
  std::vector<HypothesisCloud> mixed = clouds(30);
  HypothesisCloud big;
  big.source = "source_1";
  big.t_s = 0.5;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 12000; ++i) big.push_back(u(rng), u(rng), u(rng), 0.5, u(rng), u(rng), u(rng));
  mixed.insert(mixed.begin() + 20, big);
  const std::string bytes = write_log(mixed, 0);
  ASSERT_GT(bytes.size(), 2u * (256u << 10));
  std::vector<std::string> cases = {bytes};
  for (std::size_t cut = 100; cut < bytes.size(); cut += bytes.size() / 7) cases.push_back(bytes.substr(0, cut));
  for (const std::size_t at : {bytes.size() / 3, bytes.size() / 2, bytes.size() - 40}) {
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ 1);
    cases.push_back(flipped);
  }
  const auto whole = [](Reader r) {
    std::vector<std::string> seen;
    Chunk c;
    while (r.next(c))
      seen.push_back(std::to_string(c.number) + " " + std::to_string(c.offset) + " " +
                     std::string(reinterpret_cast<const char*>(c.payload.data()), c.payload.size()));
    if (r.damage()) seen.push_back("damage: " + *r.damage());
    return seen;
  };
  std::size_t damaged = 0;
  for (const std::string& log : cases) {
    const auto* p = reinterpret_cast<const std::byte*>(log.data());
    const auto in_memory = whole(Reader::from_bytes(std::vector<std::byte>(p, p + log.size()), "log.cfl", kLimit));
    for (const std::size_t block : {Reader::kReadAheadBytes, std::size_t{4096}, std::size_t{61}}) {
      std::istringstream in(log);
      EXPECT_EQ(whole(Reader::from_stream(in, "log.cfl", kLimit, log.size(), block)), in_memory)
          << log.size() << " bytes, blocks of " << block;
    }
    damaged += in_memory.back().rfind("damage: ", 0) == 0;
  }
  EXPECT_EQ(damaged, cases.size() - 1) << "every case but the clean log holds damage";
}

TEST(Cfl, MalformedPayloadsAreRejectedWithAReason) {
  // Well-formed chunks (valid checksums) whose payloads do not hold their records.
  HypothesisCloud c;
  c.source = "a";
  c.push_back(0.1, 0.2, 0.3, 0.5);
  std::string payload;
  cfl::encode_cloud(c, payload);
  const auto decode = [](cfl::ChunkKind kind, const std::string& p) {
    const std::string bytes = [&] {
      std::ostringstream out;
      cfl::Writer w(out, cfl::Content::kClouds);
      w.chunk(kind, p);
      return out.str();
    }();
    Reader r = reader_of(bytes);
    Chunk chunk;
    EXPECT_TRUE(r.next(chunk));
    FuseRecordView record;
    cfl::decode_fuse_chunk(chunk, record);
  };
  EXPECT_NO_THROW(decode(cfl::ChunkKind::kCloud, payload));
  EXPECT_THROW(decode(cfl::ChunkKind::kCloud, payload.substr(0, payload.size() - 8)), InputError);  // a column short
  EXPECT_THROW(decode(cfl::ChunkKind::kCloud, payload + std::string(8, '\0')), InputError);  // bytes left over
  std::string huge = payload;
  const std::uint64_t points = std::uint64_t{1} << 61;  // n · 8 would overflow
  std::memcpy(huge.data() + 8, &points, sizeof points);
  EXPECT_THROW(decode(cfl::ChunkKind::kCloud, huge), InputError);
  std::string type = payload;
  type[16] = 7;
  EXPECT_THROW(decode(cfl::ChunkKind::kCloud, type), InputError);
  EXPECT_THROW(decode(cfl::ChunkKind::kSensorRecord, payload), InputError);  // not a cloud log's kind
  EXPECT_THROW(decode(static_cast<cfl::ChunkKind>(99), payload), InputError);
  std::string sources;
  cfl::encode_sources({"a", "b"}, sources);
  EXPECT_NO_THROW(decode(cfl::ChunkKind::kSources, sources));
  EXPECT_THROW(decode(cfl::ChunkKind::kSources, sources.substr(0, sources.size() - 1)), InputError);
  std::string twice;
  cfl::encode_sources({"a", "a"}, twice);
  EXPECT_THROW(decode(cfl::ChunkKind::kSources, twice), InputError);  // as the text log refuses it
  std::string many = sources;
  const std::uint32_t count = 0xFFFFFFFF;
  std::memcpy(many.data(), &count, sizeof count);  // 4 G names in a few bytes: refused before any is made
  EXPECT_THROW(decode(cfl::ChunkKind::kSources, many), InputError);
  HypothesisCloud named = c;
  named.source = "\xff\xfe";  // not UTF-8: it could not be written back as JSON
  std::string bad_name;
  cfl::encode_cloud(named, bad_name);
  EXPECT_THROW(decode(cfl::ChunkKind::kCloud, bad_name), InputError);
  named.source = "";
  cfl::encode_cloud(named, bad_name);
  EXPECT_THROW(decode(cfl::ChunkKind::kCloud, bad_name), InputError);
  std::string padding = payload;
  padding[24 + 1] = 'x';  // inside the source name's padding
  EXPECT_THROW(decode(cfl::ChunkKind::kCloud, padding), InputError);
}

TEST(CflValueTree, JsonValuesComeBackTheSame) {
  const std::vector<std::string> records = {
      R"({"t": 0, "type": "joints", "positions": {"a": 0.5, "b": -1, "c": 2, "d": 1e300, "e": -0.0}})",
      R"({"t": 0.1, "type": "points", "frame": "camera", "points": [[0.1, 0.2, 0.3], [-0.0, 5e-324, 1.5]]})",
      R"({"t": 0.1, "type": "points", "points": [[1, 2, 3]], "x": [], "y": [0.5, 1], "s": "caf\u00e9 \"q\"", "n": null, "b": [true, false]})",
      R"({"t": 18446744073709551615, "type": "tactile", "values": [0.25, 0.5, 0.75], "v": -9223372036854775808})",
  };
  for (const std::string& line : records) {
    std::string payload, again;
    cfl::encode_value_tree(line, 3, payload);
    const nlohmann::json back =
        cfl::decode_value_tree({reinterpret_cast<const std::byte*>(payload.data()), payload.size()}, 3);
    const nlohmann::json want = nlohmann::json::parse(line);
    EXPECT_EQ(back, want) << line;
    EXPECT_EQ(back.dump(), want.dump()) << line;  // the same types too: 2 stays an integer, -0.0 a float
    cfl::encode_value_tree(back.dump(), 3, again);
    EXPECT_EQ(again, payload) << line;
  }
}

TEST(CflValueTree, BadTreesAreRejected) {
  std::string payload;
  cfl::encode_value_tree(R"({"points": [[0.1, 0.2, 0.3]], "k": "v"})", 3, payload);
  const auto decode = [](const std::string& p, int depth) {
    return cfl::decode_value_tree({reinterpret_cast<const std::byte*>(p.data()), p.size()}, depth);
  };
  EXPECT_NO_THROW(decode(payload, 3));
  EXPECT_THROW(decode(payload, 2), InputError);  // deeper than allowed
  for (std::size_t cut = 0; cut < payload.size(); ++cut) EXPECT_THROW(decode(payload.substr(0, cut), 3), InputError);
  EXPECT_THROW(decode(payload + "x", 3), InputError);
  EXPECT_THROW(decode(std::string(1, '\x63'), 3), InputError);  // unknown tag
  std::string nan_tree(1, '\x05');
  const double nan = std::nan("");
  nan_tree.append(reinterpret_cast<const char*>(&nan), 8);
  EXPECT_THROW(decode(nan_tree, 3), InputError);  // JSON cannot hold it
  EXPECT_THROW(decode(std::string("\x06\x01\x00\x00\x00\xff", 6), 3), InputError);  // a string that is not UTF-8
  EXPECT_THROW(decode(std::string("\x07\xff\xff\xff\x7f\x00", 6), 3), InputError);  // 2^31 values in 6 bytes
  std::string deep;  // arrays of one array, 100 000 deep
  for (int i = 0; i < 100000; ++i) deep += std::string("\x07\x01\x00\x00\x00", 5);
  EXPECT_THROW(decode(deep, 3), InputError);  // refused at depth 3, not a stack overflow
}

}  // namespace
}  // namespace contactfuse
