// `contactfuse experiment`: the seed's touch experiment (§4.7.1, Table 4.1) re-run in simulation.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/cli.hpp"
#include "util/atomic_file.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/sim/experiment_report.hpp"
#include "contactfuse/sim/experiment_runner.hpp"
#include "util/text_format.hpp"

namespace contactfuse::cli {
namespace {

constexpr const char* kFooter =
    R"(The shipped robot approaches each object on the table from seeded directions (docs/experiment.md),
leading with finger 1's tip or with the tactile pads of two fingers (often two simultaneous contacts),
stops at first contact plus an 8 mm push and holds, with the object sliding under the push (or fixed:
--fixed-object). Every touch becomes a sensor log with exact ground truth; each configuration (Tactile,
Force, Range, All, All+Simulator: the generators it enables, the same integrator; then All+Motion and
the seed's own methods, the rows named ... (seed)) runs on every log as `contactfuse run` does.
Model errors a real robot has are on by default: joint calibration offsets (--joint-offset), camera
extrinsic error (--camera-translation-error, --camera-rotation-error) and latency (--camera-latency), a
real surface off its sphere model (--sphere-model-error), the hand's inertial load on the F/T sensor
(--no-hand-inertia) and contact friction (--friction); --exact-models turns them all off.
Measures (strict, at the last frame of each touch, the hold): true and reported contacts matched one to
one within --match-radius (2 cm); matched/total contacts, touches whose every contact is matched, ε and
σ over matched contacts, false = unmatched reported contacts at that frame, persistence (share of the
frames in contact where the contact is matched), latency (first true contact of 0.1 N to the first
started event within the radius). The loose measure (nearest contact of any frame within 10 cm) is
printed last, for comparison only.
Objects: names of data/objects/NAME.obj (beside the robot folder), or paths to closed OBJ meshes in any
pose: each is set on the table in a stable resting pose (its convex hull's facet under the centre of
mass; --rest settle: set down as given and toppled until stable, lowest: the lowest centre of mass),
centre of mass over the table's object point. The shipped objects keep their orientation.
Outputs in --out DIR: table.csv, table.md, touches.csv, figure.svg (Fig. 4.15 style), and
hypotheses.ply / hypotheses.ot (the first touch's fused space under All+Simulator).
Exit status: 0 done, 1 some generator could not use its input, 2 usage or I/O error, 3 internal error.)";

struct ExperimentArgs {
  std::string robot_dir = "data/robot";
  std::vector<std::string> objects = {"box", "cylinder", "sprayer"};
  std::optional<std::string> config_path, write_logs;
  std::string out_dir = "experiment";
  std::optional<int> threads;
  std::string rest = "settle";
  bool exact_models = false, no_hand_inertia = false;
  std::vector<std::string> rows;  // empty: every configuration
  ExperimentConfig config;
};

std::vector<ExperimentObject> resolve_objects(const ExperimentArgs& args) {
  namespace fs = std::filesystem;
  std::vector<ExperimentObject> out;
  for (const std::string& o : args.objects) {
    const bool path = o.find('/') != std::string::npos || fs::path(o).extension() == ".obj";
    const fs::path mesh = path ? fs::path(o) : fs::path(args.robot_dir).parent_path() / "objects" / (o + ".obj");
    out.push_back({path ? fs::path(o).stem().string() : o, fs::absolute(mesh).lexically_normal().string()});
  }
  return out;
}

/// The model errors of the run, for table.md's first note.
std::string model_errors_note(const ExperimentConfig& c) {
  const ModelErrorConfig& e = c.errors;
  return "; model errors: joint offsets σ " + format_number(1000 * e.joint_offset_rad) + " mrad, camera extrinsics σ " +
         format_number(1000 * e.camera_translation_m) + " mm and " + format_number(1000 * e.camera_rotation_rad) +
         " mrad per axis, camera latency " + format_number(e.camera_latency_s) + " s, sphere model off by σ " +
         format_number(1000 * e.sphere_model_m) + " mm, hand inertia " + (e.hand_inertia ? "read" : "off") +
         ", contact friction μ " + format_number(c.plan.friction_coefficient) +
         (c.plan.object_fixed ? ", the object fixed to the table" : ", the object free to slide");
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically<OutputError>(path.string(), text, "log");
}

std::string truth_json(const ExperimentTouchLog& log) {
  const auto points = [](const FrameTruth& f) {
    std::string s = "[";
    for (std::size_t i = 0; i < f.contacts.size(); ++i) {
      const Eigen::Vector3d& p = f.contacts[i].position_m;
      if (i > 0) s += ", ";
      append_triple(s, p.x(), p.y(), p.z(), ", ");
    }
    return s + "]";
  };
  std::string s =
      "{\"contacts\": " + (log.truth.empty() ? std::string("[]") : points(log.truth.back())) + ", \"frames\": [";
  for (std::size_t k = 0; k < log.truth.size(); ++k)
    s += (k ? ", " : "") + std::string("{\"t\": ") + format_number(log.truth[k].t_s) +
         ", \"contacts\": " + points(log.truth[k]) + "}";
  return s + "]}\n";
}

/// The command line's choices on top of the run config: the rows, the model errors, the resting rule.
/// Throws Error for a row that does not exist or a value out of range.
void apply_experiment_options(ExperimentArgs& args) {
  if (args.config_path) args.config.run = load_run_config(*args.config_path);
  if (args.threads) args.config.threads = *args.threads;
  if (!args.rows.empty()) {
    std::vector<ExperimentConfiguration> chosen;
    for (const std::string& name : args.rows) {
      const auto& all = args.config.configurations;
      const auto it =
          std::find_if(all.begin(), all.end(), [&](const ExperimentConfiguration& c) { return c.name == name; });
      if (it == all.end()) {
        std::string known;
        for (const auto& c : all) known += (known.empty() ? "" : ", ") + c.name;
        throw InputError("--rows: no configuration '" + name + "' (known: " + known + ")");
      }
      chosen.push_back(*it);
    }
    args.config.configurations = chosen;
    if (std::none_of(chosen.begin(), chosen.end(),
                     [&](const auto& c) { return c.name == args.config.space_configuration; }))
      args.config.space_configuration = chosen.front().name;
  }
  if (args.no_hand_inertia) args.config.errors.hand_inertia = false;
  if (args.exact_models)
    args.config.errors = {0.0, 0.0, 0.0, 0.0, false, 0.0}, args.config.plan.friction_coefficient = 0.0;
  args.config.resting_rule = args.rest == "lowest" ? RestingRule::kLowestCentreOfMass : RestingRule::kSettle;
  args.config.validate();
}

/// Progress on standard error: a bar on a terminal, plain lines otherwise. Called from any worker.
std::function<void(std::size_t, std::size_t)> touch_progress() {
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  const auto start = std::chrono::steady_clock::now();
  auto print = std::make_shared<std::mutex>();
  return [terminal, start, print](std::size_t done, std::size_t total) {
    const std::lock_guard<std::mutex> lock(*print);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (terminal) {
      const std::size_t filled = total ? 30 * done / total : 30;
      std::cerr << "\r[" << std::string(filled, '#') << std::string(30 - filled, '.') << "] " << done << "/" << total
                << " touches, " << std::fixed << std::setprecision(1) << seconds << " s" << (done == total ? "\n" : "")
                << std::flush;
    } else {
      std::cerr << "contactfuse experiment: " << done << "/" << total << " touches\n";
    }
  };
}

/// Each object set on the table in another pose than its file's: the facet it rests on, and why.
void report_resting_poses(const ExperimentResult& result, const std::vector<ExperimentObject>& objects) {
  for (std::size_t i = 0; i < result.resting_poses.size() && i < objects.size(); ++i) {
    const RestingPose& rest = result.resting_poses[i];
    if (rest.pose.linear().isIdentity(1e-12) && rest.pose.translation().norm() < 1e-6)
      continue;  // as given (to the OBJ's 10 µm)
    std::cerr << "contactfuse experiment: " << objects[i].name << " rests on its hull facet of outward normal ("
              << std::fixed << std::setprecision(3) << rest.facet_normal.x() << ", " << rest.facet_normal.y() << ", "
              << rest.facet_normal.z() << ") in the file's frame, centre of mass " << std::setprecision(2)
              << 100 * rest.com_height_m << " cm above the table, " << rest.stable_facets << " of " << rest.facets
              << " facets stable, " << rest.topples << " topples from the facet nearest -z" << std::defaultfloat
              << '\n';
  }
}

/// table.csv, table.md (with the notes on what was simulated and how it was scored), touches.csv,
/// figure.svg, and with --write-logs every touch's sensor log and truth. Throws OutputError.
void write_experiment_files(const ExperimentArgs& args, const std::vector<ExperimentObject>& objects,
                            const ExperimentResult& result) {
  namespace fs = std::filesystem;
  write_table_csv(result.table, (fs::path(args.out_dir) / "table.csv").string());
  std::ostringstream notes;
  notes << "Simulated: " << objects.size() << " objects, " << args.config.touches_per_object << " touches each, seed "
        << args.config.seed << ", noise scale " << format_number(args.config.noise_scale) << ", perceived pose error "
        << format_number(100 * args.config.pose_error_m) << " cm per axis" << model_errors_note(args.config)
        << ". Scored at each touch's last frame (the hold), one-to-one within "
        << format_number(100 * args.config.metrics.match_radius_m)
        << " cm; persistence over every frame in contact; latency from "
        << "the first true contact of " << format_number(args.config.metrics.started_force_n)
        << " N to the first started event within the match radius (in brackets: the touches that have one). The "
           "loose column "
        << "is the earlier measure (nearest contact of any frame within "
        << format_number(100 * args.config.metrics.any_frame_radius_m)
        << " cm, not one-to-one), for comparison only. The seed's figures are from 43 touches on a real robot "
           "(§4.7.1), "
        << "scored by hand, one contact a touch.";
  std::vector<std::string> names;
  for (const auto& c : args.config.configurations) names.push_back(c.name);
  std::ostringstream kinds;
  kinds << "By touch: contacts matched at the hold in touches with one true contact / in touches with two or more (the "
           "force-torque and range generators are single-contact: of simultaneous contacts they explain one at best):";
  const auto one = summarize(touches_with(result.scores, false), names),
             more = summarize(touches_with(result.scores, true), names);
  for (std::size_t k = 0; k < names.size(); ++k)
    kinds << " " << names[k] << " " << one[k].detected << "/" << one[k].total << ", " << more[k].detected << "/"
          << more[k].total << ";";
  write_table_md(result.table, {notes.str(), kinds.str()}, (fs::path(args.out_dir) / "table.md").string());
  write_touches_csv(result.scores, (fs::path(args.out_dir) / "touches.csv").string());
  write_figure_svg(result.scores, names, (fs::path(args.out_dir) / "figure.svg").string());
  if (args.write_logs) {
    fs::create_directories(*args.write_logs);
    for (const ExperimentTouchLog& log : result.logs) {
      std::ostringstream name;
      name << log.object << '_' << std::setw(2) << std::setfill('0') << log.touch;
      write_text(fs::path(*args.write_logs) / (name.str() + ".jsonl"), log.log);
      write_text(fs::path(*args.write_logs) / (name.str() + ".truth.json"), truth_json(log));
    }
  }
}

/// The table on standard output: the strict measures first (experiment_metrics.hpp); the loose one
/// last, for comparison, and the seed's figures beside.
void print_table(const ExperimentResult& result) {
  std::cout << std::left << std::setw(22) << "configuration" << std::setw(16) << "matched" << std::setw(10) << "touches"
            << std::setw(8) << "eps cm" << std::setw(10) << "sigma cm" << std::setw(7) << "false" << std::setw(9)
            << "persist" << std::setw(10) << "latency s"
            << "loose(10cm any frame)  seed: detected eps cm\n";
  for (const TableRow& r : result.table) {
    std::ostringstream matched, touches, loose;
    matched << r.detected << "/" << r.total << " (" << std::fixed << std::setprecision(0) << 100 * r.detection_rate
            << "%)";
    touches << r.touches_detected << "/" << r.touches_total;
    loose << r.detected_any_frame << "/" << r.total;
    if (r.detected_any_frame) loose << ", " << std::fixed << std::setprecision(2) << r.epsilon_any_frame_cm;
    const auto number = [](bool defined, double v) {  // nothing matched: no ε or σ to show
      std::ostringstream f;
      if (defined)
        f << std::fixed << std::setprecision(2) << v;
      else
        f << "-";
      return f.str();
    };
    std::cout << std::setw(22) << r.configuration << std::setw(16) << matched.str() << std::setw(10) << touches.str()
              << std::setw(8) << number(r.detected, r.epsilon_cm) << std::setw(10) << number(r.detected, r.sigma_cm)
              << std::setw(7) << r.false_contacts << std::setw(9) << number(true, r.persistence) << std::setw(10)
              << number(r.latency_s.has_value(), r.latency_s.value_or(0)) << std::setw(23) << loose.str();
    for (const SeedRow& s : kSeedTable)
      if (r.configuration == s.configuration) std::cout << s.detected << "/" << s.total << "  " << s.epsilon_cm;
    std::cout << '\n';
  }
}

/// What failed, on standard error: the logs are generated, so a failure is ours or the config's: say
/// which, never only the status.
void report_failures(const ExperimentResult& result, const std::string& out_dir) {
  constexpr std::size_t kShown = 10;
  for (std::size_t i = 0; i < result.failure_messages.size() && i < kShown; ++i)
    std::cerr << "contactfuse experiment: " << result.failure_messages[i] << '\n';
  if (result.failure_messages.size() > kShown)
    std::cerr << "contactfuse experiment: ... and " << result.failure_messages.size() - kShown << " more messages\n";
  if (result.generator_failures > 0)
    std::cerr << "contactfuse experiment: " << result.generator_failures
              << " generator runs or records failed (exit status 1)\n";
  std::cerr << "contactfuse experiment: outputs in " << out_dir << "/ (table.csv, table.md, touches.csv, figure.svg, "
            << "hypotheses.ply, hypotheses.ot)\n";
}

int experiment(ExperimentArgs& args) {
  namespace fs = std::filesystem;
  std::optional<RobotDescription> model;
  try {
    apply_experiment_options(args);
    model = load_robot_description(args.robot_dir);
  } catch (const Error& e) {
    return usage_error("experiment", e.what());
  }
  for (const std::string& w : model->spheres.warnings) std::cerr << "contactfuse experiment: warning: " << w << '\n';
  const std::vector<ExperimentObject> objects = resolve_objects(args);
  std::error_code error;
  fs::create_directories(args.out_dir, error);
  if (error) return usage_error("experiment", "cannot create output folder '" + args.out_dir + "': " + error.message());
  args.config.space_prefix = (fs::path(args.out_dir) / "hypotheses").string();
  ExperimentResult result;
  try {
    result = run_experiment(*model, objects, args.config, touch_progress());
    report_resting_poses(result, objects);
    for (const std::string& note : result.notes) std::cerr << "contactfuse experiment: note: " << note << '\n';
    write_experiment_files(args, objects, result);
  } catch (const OutputError& e) {
    std::cerr << "contactfuse experiment: " << e.what() << '\n';
    return 2;
  } catch (const Error& e) {  // a mesh that cannot be read, an object no approach reaches
    return usage_error("experiment", e.what());
  }
  print_table(result);
  report_failures(result, args.out_dir);
  return result.generator_failures > 0 ? 1 : 0;
}

}  // namespace

Command add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  CLI::App* verb = app.add_subcommand("experiment",
                                      "re-run the seed's touch experiment (Table 4.1) in simulation:\n"
                                      "touches, sensor logs, every configuration, the table and pictures");
  verb->footer(kFooter);
  verb->add_option("--robot", args->robot_dir, "robot description folder (docs/robot.md)")
      ->type_name("DIR")
      ->capture_default_str();
  verb->add_option("--objects", args->objects, "object names or OBJ paths, comma-separated")
      ->type_name("LIST")
      ->delimiter(',')
      ->default_str("box,cylinder,sprayer");
  verb->add_option("--rest", args->rest,
                   "resting pose of each object: settle (as given, toppled until stable) or lowest")
      ->type_name("RULE")
      ->capture_default_str()
      ->check(CLI::IsMember({"settle", "lowest"}));
  verb->add_option("--touches", args->config.touches_per_object, "touches per object, in [1, 1000]")
      ->type_name("N")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  verb->add_option("--seed", args->config.seed, "seed of the approach directions and every sensor's noise")
      ->type_name("N")
      ->capture_default_str();
  verb->add_option("--noise", args->config.noise_scale,
                   "multiplies every sensor noise and fault rate, S >= 0 (not the model errors)")
      ->type_name("S")
      ->capture_default_str()
      ->check(number_in(0.0, 1000.0, false));
  verb->add_option(
          "--pose-error", args->config.pose_error_m,
          "sigma per axis of the perceived object pose the simulator uses, metres (the seed's 0.02); x --noise;\n"
          "the simulator refines it on the camera's cloud first (simulator.refine; not in the (seed) rows)")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0, false));
  verb->add_option("--match-radius", args->config.metrics.match_radius_m,
                   "a true contact is matched, one to one, to a reported contact within M metres at the hold")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(0.0, 10.0, true));
  verb->add_option("--any-frame-radius", args->config.metrics.any_frame_radius_m,
                   "radius of the loose comparison column (nearest contact of any frame), metres")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(0.0, 10.0, true));
  verb->add_option("--joint-offset", args->config.errors.joint_offset_rad,
                   "sigma of each joint's calibration offset for the run, radians (0 = exact kinematics)")
      ->type_name("RAD")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0, false));
  verb->add_option("--camera-translation-error", args->config.errors.camera_translation_m,
                   "sigma per axis of the camera's extrinsic translation error for the run, metres")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0, false));
  verb->add_option("--camera-rotation-error", args->config.errors.camera_rotation_rad,
                   "sigma per axis of the camera's extrinsic rotation error for the run, radians")
      ->type_name("RAD")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0, false));
  verb->add_option("--sphere-model-error", args->config.errors.sphere_model_m,
                   "sigma of the real robot surface's difference from its sphere model (centres, radii), metres")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0, false));
  verb->add_option("--camera-latency", args->config.errors.camera_latency_s,
                   "depth camera latency, seconds, rounded to whole frames (the cloud shows an older scene)")
      ->type_name("S")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0, false));
  verb->add_flag("--no-hand-inertia", args->no_hand_inertia, "the F/T sensor does not read the hand's inertial load");
  verb->add_option("--friction", args->config.plan.friction_coefficient,
                   "Coulomb friction coefficient at the hand's contacts (0 = frictionless)")
      ->type_name("MU")
      ->capture_default_str()
      ->check(number_in(0.0, 10.0, false));
  verb->add_flag("--fixed-object", args->config.plan.object_fixed,
                 "fix the object to the table, as the seed did (it never slides; the hand presses 3 mm)");
  verb->add_flag("--exact-models", args->exact_models,
                 "no model error: joint offsets, camera extrinsics and latency, sphere model error, hand inertia\n"
                 "and friction all off (the earlier, exact-model experiment)");
  verb->add_option("--rows", args->rows, "only these configurations, comma-separated (default: all nine)")
      ->type_name("LIST")
      ->delimiter(',');
  verb->add_option("--config", args->config_path, "YAML run config of every row (data/config/defaults.yml)")
      ->type_name("FILE");
  verb->add_option("--out", args->out_dir, "folder for the tables and pictures")
      ->type_name("DIR")
      ->capture_default_str();
  verb->add_option("--write-logs", args->write_logs, "also write every touch's sensor log and truth here")
      ->type_name("DIR");
  add_threads_option(*verb, args->threads, "0");
  return [args] { return experiment(*args); };
}

}  // namespace contactfuse::cli
