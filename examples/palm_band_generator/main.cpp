// `contactfuse run` with one more generator: registers palm_band, then runs the run job on a sensor
// log with a run config that turns it on, writing the frames (the `run` output format) to stdout.
//   palm_band ROBOT_DIR SENSOR_LOG RUN_CONFIG
#include <cstdio>
#include <iostream>
#include <sstream>

#include <contactfuse/core/errors.hpp>
#include <contactfuse/io/run_config.hpp>
#include <contactfuse/model/sensor_model.hpp>
#include <contactfuse/streams/generate_stream.hpp>
#include <contactfuse/streams/log_input.hpp>

#include "palm_band_generator.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s ROBOT_DIR SENSOR_LOG RUN_CONFIG\n", argv[0]);
    return 2;
  }
  try {
    register_palm_band_generator();  // before the config is read: it names the generator
    const contactfuse::RunConfig config = contactfuse::load_run_config(argv[3]);
    const contactfuse::RobotDescription model = contactfuse::load_robot_description(argv[1]);
    contactfuse::GeneratorSet generators(model.robot, model.sensors, config.generators);
    contactfuse::Integrator integrator(config.integrator);
    contactfuse::LogInput log = contactfuse::LogInput::open(argv[2]);
    contactfuse::GenerateStreamOptions options;
    const std::string path = argv[2];
    options.base_dir = path.substr(0, path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/'));
    options.detach_after_s = config.integrator.timeout_s;
    const contactfuse::GenerateStats stats =
        contactfuse::generate_log(log, std::cout, std::cerr, model.sensors, generators, &integrator, options);
    std::fprintf(stderr, "palm_band: %zu sensor frames, %zu clouds, %zu frames, %zu failures\n", stats.sensor_frames,
                 stats.clouds, stats.frames, stats.failures);
    return stats.failures == 0 && stats.rejected == 0 ? 0 : 1;
  } catch (const contactfuse::Error& e) {
    std::fprintf(stderr, "palm_band: %s\n", e.what());
    return 2;
  }
}
