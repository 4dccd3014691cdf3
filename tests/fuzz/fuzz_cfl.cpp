// A .cfl log (docs/formats.md, "Binary logs"): the reader over the bytes, every chunk decoded as a
// fuse record or a sensor record, as fuse and generate would.
#include <cstring>
#include <vector>

#include "contactfuse/model/sensor_model.hpp"
#include "fuzz_common.hpp"
#include "io/cfl_reader.hpp"
#include "io/cfl_records.hpp"
#include "io/sensor_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace contactfuse;
  static const RobotDescription robot = load_robot_description(CONTACTFUSE_DATA_DIR "/robot");
  std::vector<std::byte> bytes(size);
  if (size) std::memcpy(bytes.data(), data, size);
  fuzz::expect_answer([&] {
    cfl::Reader reader = cfl::Reader::from_bytes(std::move(bytes), "fuzz.cfl", std::size_t{1} << 24);
    cfl::Chunk chunk;
    FuseRecordView fuse;
    SensorRecord sensor;
    while (reader.next(chunk)) {
      fuzz::expect_answer([&] {
        if (chunk.kind == cfl::ChunkKind::kSensorRecord)
          parse_sensor_chunk(chunk.payload, robot.sensors, "", sensor);
        else
          cfl::decode_fuse_chunk(chunk, fuse);
      });
    }
    (void)reader.damage();
  });
  return 0;
}
