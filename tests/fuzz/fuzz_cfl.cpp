// A .cfl log (docs/formats.md, "Binary logs"): the reader over the bytes, every chunk decoded as a
// fuse record or a sensor record, as fuse and generate would; and the same bytes read as a stream
// (standard input, chunk by chunk) and as a file of that size read ahead in small blocks (what `fuse
// FILE.cfl` does with 256 KiB ones), which must hand out the same chunks and find the same damage (a
// file's, word for word).
#include <cstdlib>
#include <functional>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "contactfuse/model/sensor_model.hpp"
#include "fuzz_common.hpp"
#include "io/cfl_reader.hpp"
#include "io/cfl_records.hpp"
#include "io/sensor_log.hpp"

namespace {

/// What a reader hands out: each chunk as text, and its damage whole and cut to where a stream and a
/// file say different things (how much was left unread).
struct Read {
  std::string chunks, damage, damage_cut;
  bool refused = false;
  bool operator==(const Read&) const = default;
};

Read everything_read(contactfuse::cfl::Reader& reader, const std::function<void(const contactfuse::cfl::Chunk&)>& use) {
  Read seen;
  contactfuse::cfl::Chunk chunk;
  while (reader.next(chunk)) {
    seen.chunks += std::to_string(static_cast<int>(chunk.kind)) + " " + std::to_string(chunk.offset) + " " +
                   std::to_string(chunk.raw_bytes) + " " +
                   std::string(reinterpret_cast<const char*>(chunk.payload.data()), chunk.payload.size()) + "\n";
    if (use) use(chunk);
  }
  if (const auto& damage = reader.damage()) {
    seen.damage = *damage;
    seen.damage_cut = damage->substr(0, std::min(damage->find("; the "), damage->find("; none ")));
  }
  return seen;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  static const RobotDescription robot = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  constexpr std::size_t kLimit = std::size_t{1} << 24;
  std::vector<std::byte> bytes(size);
  if (size) std::memcpy(bytes.data(), data, size);
  Read from_bytes, from_stream, from_file;
  try {
    cfl::Reader reader = cfl::Reader::from_bytes(std::move(bytes), "fuzz.cfl", kLimit);
    FuseRecordView fuse;
    SensorRecord sensor;
    from_bytes = everything_read(reader, [&](const cfl::Chunk& chunk) {
      fuzz::expect_answer([&] {
        if (chunk.kind == cfl::ChunkKind::kSensorRecord)
          parse_sensor_chunk(chunk.payload, robot.sensors, "", sensor);
        else
          cfl::decode_fuse_chunk(chunk, fuse);
      });
    });
  } catch (const Error&) {
    from_bytes.refused = true;
  }
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    cfl::Reader reader = cfl::Reader::from_stream(in, "fuzz.cfl", kLimit);
    from_stream = everything_read(reader, nullptr);
  } catch (const Error&) {
    from_stream.refused = true;
  }
  try {
    // Read ahead in blocks of 1 to 256 bytes (the first byte after the file header says how many), so
    // that the inputs' chunks cross block boundaries as a large file's do with the 256 KiB blocks.
    const std::size_t block = size > 32 ? 1 + data[32] : 64;
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    cfl::Reader reader = cfl::Reader::from_stream(in, "fuzz.cfl", kLimit, size, block);
    from_file = everything_read(reader, nullptr);
  } catch (const Error&) {
    from_file.refused = true;
  }
  // A finding: the readers differ (a stream in all but how much it left unread).
  const bool same_as_stream = from_bytes.refused == from_stream.refused && from_bytes.chunks == from_stream.chunks &&
                              from_bytes.damage_cut == from_stream.damage_cut;
  if (!same_as_stream || !(from_bytes == from_file)) std::abort();
  return 0;
}
