#include "cli/generate_command.hpp"

#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include "contactfuse/run_config.hpp"
#include "generate_stream.hpp"

namespace contactfuse::cli {
namespace {

constexpr const char* kHelp = R"(usage: contactfuse generate LOG --robot DIR [--config FILE] [-o CLOUDS] [options]
       contactfuse run      LOG --robot DIR [--config FILE] [-o FRAMES] [options]

generate turns a sensor log into clouds of contact hypotheses, one per generator and sensor frame,
in the input format of `contactfuse fuse`. run generates and fuses in one process and writes frames
of contacts, exactly what `generate LOG | fuse -` gives with the same integrator settings.

  LOG                   JSON Lines sensor log, or - for standard input
  --robot DIR           DIR/robot.urdf, DIR/spheres.yml (sphere model) and DIR/sensors.yml
  --config FILE         YAML: which generators run, their parameters, integrator and scene
                        (every key optional; data/config/defaults.yml lists them with their defaults)
  -o, --output FILE     where clouds (generate) or frames (run) go (default: standard output)
  --threads N           parallel threads, 0 = all cores (default: the config's, else 0);
                        output never depends on it
  --max-record-mib N    reject records longer than N MiB without parsing them (default 64)
  -h, --help            this text

Sensor log records, one JSON object a line, in time order; records with the same t form a frame:
  {"t": 0.1, "type": "joints", "positions": {"arm_joint_1": 0.3, ...}}        rad or m
  {"t": 0.1, "type": "hand", "commanded": false, "actuated": false}          the fingers' flags
  {"t": 0.1, "type": "wrench", "wrench": [fx, fy, fz, tx, ty, tz]}            on the hand, N and N m,
                                                                            force-torque sensor frame
  {"t": 0.1, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": [...]}
  {"t": 0.1, "type": "points", "frame": "camera", "points": [[x, y, z], ...]}  or "pcd": "FILE.pcd";
                                                                            frame camera (default) or root
  {"t": 0.1, "type": "object_pose", "mesh": "objects/box.obj", "position": [x, y, z],
   "orientation": [qx, qy, qz, qw]}                                         perceived object, root frame
Relative paths are relative to the log's folder. Joint values and hand flags persist.

Generators (run when their input is in a frame, unless the config disables them):
  tactile (regular)       taxels above a noise floor, value / max (Eq. 4.6)
  force_torque (regular)  line of action of the wrench on the hand's sphere model, 1/n (Eq. 4.8-4.9)
  range (regular)         occupancy grid from the first object cloud; on object motion (ICP),
                          likely occupied voxels touching the robot, 1/n (Eq. 4.10-4.11)
  finger_pose (regular)   a compliant joint pushed off its reference while the hand is neither
                          commanded nor actuated: the finger's surface, 1/n
  motion (support, 0.3)   the surface of the robot at q + (q - q_prev) (Eq. 4.12-4.13)
  simulator (support, 0.5) the robot's surface touching the object mesh at its perceived pose
  null (null)             the config's boxes, and with swept: true the space the robot swept
Every generator that runs writes a cloud, empty when it finds nothing (none when it fails). Before a
generator's first cloud a {"sources": [...]} record declares it, so a sensor frame's clouds complete
one frame together; a generator silent for longer than integrator.timeout_s is detached
({"t", "source", "detach": true}), so frames do not wait for a sensor that went quiet.

A bad record (malformed JSON, unknown or missing field, unknown pad, wrong taxel count, negative
taxel, non-unit quaternion, unreadable PCD, time going backwards, a second wrench, points or
object_pose record or a second reading of one pad at one time) is
reported on standard error as LOG:LINE: reason and skipped. A generator that cannot use its input
is reported as LOG:LINE: GENERATOR generator: reason. A summary goes to standard error.
Exit status: 0 all accepted, 1 some rejected or failed, 2 usage, model or I/O error, 3 internal error.
Formats: docs/sensor_log.md, docs/formats.md; generators: docs/generators.md.
)";

int usage_error(const char* verb, const std::string& message) {
  std::cerr << "contactfuse " << verb << ": " << message << "\n(see contactfuse " << verb << " --help)\n";
  return 2;
}

}  // namespace

int generate_command(int argc, char** argv) {
  const char* verb = argv[0];
  const bool run = std::strcmp(verb, "run") == 0;
  std::optional<std::string> input, output, robot_dir, config_path;
  std::optional<int> threads;
  GenerateStreamOptions options;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kHelp;
      return 0;
    }
    std::optional<std::string> inline_value;
    if (arg.rfind("--", 0) == 0)
      if (const auto eq = arg.find('='); eq != std::string::npos) inline_value = arg.substr(eq + 1), arg.resize(eq);
    if (arg == "-o" || arg == "--output" || arg == "--robot" || arg == "--config" || arg == "--threads" ||
        arg == "--max-record-mib") {
      std::optional<std::string> v = inline_value;
      if (!v && i + 1 < argc) v = argv[++i];
      if (!v) return usage_error(verb, "option " + arg + " needs a value");
      if (arg == "-o" || arg == "--output") {
        output = *v;
      } else if (arg == "--robot") {
        robot_dir = *v;
      } else if (arg == "--config") {
        config_path = *v;
      } else if (arg == "--threads") {
        int n = 0;
        const auto r = std::from_chars(v->data(), v->data() + v->size(), n);
        if (r.ec != std::errc() || r.ptr != v->data() + v->size() || n < 0)
          return usage_error(verb, "--threads needs a whole number >= 0, got '" + *v + "'");
        threads = n;
      } else {
        std::size_t mib = 0;
        const auto r = std::from_chars(v->data(), v->data() + v->size(), mib);
        if (r.ec != std::errc() || r.ptr != v->data() + v->size() || mib == 0 || mib > 4096)
          return usage_error(verb, "--max-record-mib needs a whole number in [1, 4096], got '" + *v + "'");
        options.max_record_bytes = mib << 20;
      }
    } else if (arg != "-" && arg.rfind('-', 0) == 0) {
      return usage_error(verb, "unknown option '" + arg + "'");
    } else if (!input) {
      input = arg;
    } else {
      return usage_error(verb, "more than one LOG given ('" + *input + "' and '" + arg + "')");
    }
  }
  if (!input) return usage_error(verb, "missing LOG (a JSON Lines sensor log, or - for standard input)");
  if (!robot_dir) return usage_error(verb, "missing --robot DIR (a folder with robot.urdf, spheres.yml, sensors.yml)");

  namespace fs = std::filesystem;
  RunConfig config;
  std::optional<RobotDescription> model;
  try {
    if (config_path) config = load_run_config(*config_path);
    if (threads) config.generators.threads = config.integrator.threads = *threads;
    config.integrator.validate();
    model = load_robot_description(*robot_dir);
  } catch (const std::runtime_error& e) {  // ModelError, InputError: a file or value that cannot be used
    return usage_error(verb, e.what());
  }
  const RobotModel& robot = model->robot;
  const SensorModel& sensors = model->sensors;
  std::optional<GeneratorSet> generators;
  try {
    generators.emplace(robot, sensors, config.generators);
  } catch (const std::exception& e) {  // ModelError, InputError, SceneError; bad_alloc for absurd sizes
    return usage_error(verb, std::string("config: ") + e.what());
  }

  std::ifstream file;
  if (*input != "-") {
    std::error_code error;
    if (fs::is_directory(*input, error)) return usage_error(verb, "input '" + *input + "' is a directory");
    file.open(*input);
    if (!file) return usage_error(verb, "cannot open input '" + *input + "'");
    options.base_dir = fs::path(*input).parent_path().string();
  }
  options.detach_after_s = config.integrator.timeout_s;  // a source is detached when its entries have expired
  std::ofstream out_file;
  if (output && *output != "-") {
    out_file.open(*output);
    if (!out_file) return usage_error(verb, "cannot open output '" + *output + "' for writing");
  }
  std::istream& in = *input == "-" ? std::cin : file;
  std::ostream& out = out_file.is_open() ? static_cast<std::ostream&>(out_file) : std::cout;

  std::optional<Integrator> integrator;
  if (run) integrator.emplace(config.integrator);
  const std::string name = *input == "-" ? "<stdin>" : *input;
  const GenerateStats stats = generate_stream(in, name, out, std::cerr, sensors, *generators,
                                              integrator ? &*integrator : nullptr, options);
  if (stats.write_failed || !out) {
    std::cerr << "contactfuse " << verb << ": write error on '" << output.value_or("<stdout>") << "'; stopped at record "
              << stats.records << '\n';
    return 2;
  }
  if (in.bad()) {
    std::cerr << "contactfuse " << verb << ": read error on '" << *input << "' after record " << stats.records << '\n';
    return 2;
  }
  std::cerr << "contactfuse " << verb << ": " << stats.records << " records read, " << stats.rejected << " rejected, "
            << stats.sensor_frames << " sensor frames, " << stats.clouds << " clouds";
  if (run) std::cerr << ", " << stats.frames << " frames written";
  if (stats.failures > 0) std::cerr << "; " << stats.failures << " generator or fusion failures";
  if (run && stats.pending_clouds > 0) std::cerr << "; " << stats.pending_clouds << " clouds after the last frame completed no frame";
  std::cerr << '\n';
  return stats.rejected > 0 || stats.failures > 0 ? 1 : 0;
}

}  // namespace contactfuse::cli
