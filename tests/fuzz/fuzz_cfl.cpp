// A .cfl log (docs/formats.md, "Binary logs"): the reader over the bytes, every chunk decoded as a
// fuse record or a sensor record, as fuse and generate would; and the same bytes read as a stream
// (standard input, chunk by chunk) and as a file of that size (what `fuse FILE.cfl` does), which must
// hand out the same chunks and find the same damage (a file's, word for word).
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

/// Each chunk as text, and the damage: whole, or up to where a stream and a file say different things
/// (how much was left unread).
std::string everything_read(contactfuse::cfl::Reader& reader,
                            const std::function<void(const contactfuse::cfl::Chunk&)>& use, bool whole_damage) {
  std::string seen;
  contactfuse::cfl::Chunk chunk;
  while (reader.next(chunk)) {
    seen += std::to_string(static_cast<int>(chunk.kind)) + " " + std::to_string(chunk.offset) + " " +
            std::to_string(chunk.raw_bytes) + " " +
            std::string(reinterpret_cast<const char*>(chunk.payload.data()), chunk.payload.size()) + "\n";
    if (use) use(chunk);
  }
  if (const auto& damage = reader.damage())
    seen += "damage: " +
            (whole_damage ? *damage : damage->substr(0, std::min(damage->find("; the "), damage->find("; none "))));
  return seen;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  static const RobotDescription robot = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  constexpr std::size_t kLimit = std::size_t{1} << 24;
  std::vector<std::byte> bytes(size);
  if (size) std::memcpy(bytes.data(), data, size);
  std::string from_bytes, from_bytes_whole, from_stream, from_file;
  bool bytes_refused = false, stream_refused = false, file_refused = false;
  try {
    cfl::Reader reader = cfl::Reader::from_bytes(std::move(bytes), "fuzz.cfl", kLimit);
    FuseRecordView fuse;
    SensorRecord sensor;
    from_bytes_whole = everything_read(
        reader,
        [&](const cfl::Chunk& chunk) {
          fuzz::expect_answer([&] {
            if (chunk.kind == cfl::ChunkKind::kSensorRecord)
              parse_sensor_chunk(chunk.payload, robot.sensors, "", sensor);
            else
              cfl::decode_fuse_chunk(chunk, fuse);
          });
        },
        true);
    const std::size_t cut = from_bytes_whole.rfind("damage: ");
    from_bytes = from_bytes_whole;
    if (cut != std::string::npos) {
      const std::string damage = from_bytes_whole.substr(cut + 8);
      from_bytes = from_bytes_whole.substr(0, cut) +
                   "damage: " + damage.substr(0, std::min(damage.find("; the "), damage.find("; none ")));
    }
  } catch (const Error&) {
    bytes_refused = true;
  }
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    cfl::Reader reader = cfl::Reader::from_stream(in, "fuzz.cfl", kLimit);
    from_stream = everything_read(reader, nullptr, false);
  } catch (const Error&) {
    stream_refused = true;
  }
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    cfl::Reader reader = cfl::Reader::from_stream(in, "fuzz.cfl", kLimit, size);
    from_file = everything_read(reader, nullptr, true);
  } catch (const Error&) {
    file_refused = true;
  }
  // A finding: the readers differ.
  if (bytes_refused != stream_refused || bytes_refused != file_refused || from_bytes != from_stream ||
      from_bytes_whole != from_file)
    std::abort();
  return 0;
}
