// The .cfl binary log (version 1.0, docs/formats.md "Binary logs"): the layout both the reader and
// the writer follow. Little-endian throughout; every chunk starts at a multiple of 8 bytes, so the
// arrays of a stored (uncompressed) cloud can be used in place from the buffer a chunk is read into.
//
//   file header, 32 bytes   magic, version, content (clouds or sensor records), XXH3-64 of itself
//   chunk, repeated         32-byte chunk header (kind, codec, sizes, XXH3-64), payload, zero padding
//
// One chunk is one record: a chunk's number is what a JSONL line number is to the text logs.
// Thread-safety: constants and pure functions.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace contactfuse::cfl {

static_assert(std::endian::native == std::endian::little,
              ".cfl is little-endian; a big-endian reader needs byte swaps");

/// "\x89CFL\r\n\x1a\n": the high byte catches 7-bit transfers, \r\n and \x1a text-mode conversions.
inline constexpr unsigned char kMagic[8] = {0x89, 'C', 'F', 'L', '\r', '\n', 0x1a, '\n'};
inline constexpr std::uint16_t kVersionMajor = 1, kVersionMinor = 0;
inline constexpr std::size_t kFileHeaderBytes = 32, kChunkHeaderBytes = 32, kAlignment = 8;

/// What the records of a file are (file header, bytes 12–15).
enum class Content : std::uint32_t {
  kClouds = 1,  ///< hypothesis-cloud log: `fuse` input (chunk kinds kSources, kCloud, kDetach)
  kSensors = 2,  ///< sensor log: `generate` and `run` input (chunk kind kSensorRecord)
};

/// A chunk's kind (chunk header, bytes 0–3).
enum class ChunkKind : std::uint32_t {
  kSources = 1,  ///< u32 count, then count × (u32 length, UTF-8 bytes)
  kCloud = 2,  ///< CloudFixed, source bytes padded to 8, then f64 columns (below)
  kDetach = 3,  ///< f64 t, u32 source length, u32 0, source bytes
  kSensorRecord = 16,  ///< one sensor-log record as a value tree (cfl_value.hpp)
};

/// A chunk's payload encoding (chunk header, bytes 4–7).
enum class Codec : std::uint32_t { kStored = 0, kZstd = 1 };

/// The fixed start of a cloud payload. Then the source name (source_bytes, zero-padded to a multiple
/// of 8), then the f64 columns x, y, z, likelihood and, when flags has kCloudHasForce, fx, fy, fz:
/// points values each. Units as in HypothesisCloud: m, probability, N.
struct CloudFixed {
  double t_s;
  std::uint64_t points;
  std::uint8_t type;  ///< HypothesisType: 0 regular, 1 support, 2 null
  std::uint8_t flags;  ///< kCloudReplace | kCloudHasForce
  std::uint16_t reserved;  ///< 0
  std::uint32_t source_bytes;
};
static_assert(sizeof(CloudFixed) == 24);
inline constexpr std::uint8_t kCloudReplace = 1, kCloudHasForce = 2;

inline constexpr std::size_t padded(std::size_t bytes) { return (bytes + kAlignment - 1) / kAlignment * kAlignment; }

template <class T>
T load(const std::byte* at) {  // unaligned-safe read of a little-endian value
  T value;
  std::memcpy(&value, at, sizeof value);
  return value;
}

template <class T>
void append(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

const char* to_string(Content content);  ///< "hypothesis-cloud log", "sensor log"

}  // namespace contactfuse::cfl
