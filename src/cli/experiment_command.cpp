// `contactfuse experiment`: the seed's touch experiment (§4.7.1, Table 4.1) re-run in simulation.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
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

constexpr const char* kFooter = R"(The shipped robot approaches each object on the table from seeded directions (docs/experiment.md),
leading with finger 1's tip or with the tactile pads of two fingers (often two simultaneous contacts),
stops at first contact plus an 8 mm push and holds, with the object sliding under the push. Every
touch becomes a sensor log with exact ground truth; each configuration (Tactile, Force, Range, All,
All+Simulator: the generators it enables, the same integrator; then All+Motion and the seed's own
methods, the rows named ... (seed)) runs on every log as `contactfuse run` does, and the measures of the
seed's Table 4.1 are printed beside the seed's figures.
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

void write_text(const std::filesystem::path& path, const std::string& text) { write_file_atomically<OutputError>(path.string(), text, "log"); }

std::string truth_json(const ExperimentTouchLog& log) {
  const auto points = [](const FrameTruth& f) {
    std::string s = "[";
    for (std::size_t i = 0; i < f.contacts.size(); ++i) {
      const Eigen::Vector3d& p = f.contacts[i].second;
      if (i > 0) s += ", ";
      append_triple(s, p.x(), p.y(), p.z(), ", ");
    }
    return s + "]";
  };
  std::string s = "{\"contacts\": " + (log.truth.empty() ? std::string("[]") : points(log.truth.back())) + ", \"frames\": [";
  for (std::size_t k = 0; k < log.truth.size(); ++k)
    s += (k ? ", " : "") + std::string("{\"t\": ") + format_number(log.truth[k].t_s) + ", \"contacts\": " + points(log.truth[k]) + "}";
  return s + "]}\n";
}

int experiment(ExperimentArgs& args) {
  namespace fs = std::filesystem;
  std::optional<RobotDescription> model;
  try {
    if (args.config_path) args.config.run = load_run_config(*args.config_path);
    if (args.threads) args.config.threads = *args.threads;
    args.config.resting_rule = args.rest == "lowest" ? RestingRule::kLowestCentreOfMass : RestingRule::kSettle;
    args.config.validate();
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

  // Progress on standard error: a bar on a terminal, plain lines otherwise.
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  const auto start = std::chrono::steady_clock::now();
  std::mutex print;
  const auto progress = [&](std::size_t done, std::size_t total) {
    const std::lock_guard<std::mutex> lock(print);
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
  ExperimentResult result;
  try {
    result = run_experiment(*model, objects, args.config, progress);
    for (std::size_t i = 0; i < result.resting_poses.size() && i < objects.size(); ++i) {
      const RestingPose& rest = result.resting_poses[i];
      if (rest.pose.linear().isIdentity(1e-12) && rest.pose.translation().norm() < 1e-9) continue;  // as given
      std::cerr << "contactfuse experiment: " << objects[i].name << " rests on its hull facet of outward normal (" << std::fixed
                << std::setprecision(3) << rest.facet_normal.x() << ", " << rest.facet_normal.y() << ", " << rest.facet_normal.z()
                << ") in the file's frame, centre of mass " << std::setprecision(2) << 100 * rest.com_height_m
                << " cm above the table, " << rest.stable_facets << " of " << rest.facets << " facets stable, " << rest.topples
                << " topples from the facet nearest -z" << std::defaultfloat << '\n';
    }
    for (const std::string& note : result.notes) std::cerr << "contactfuse experiment: note: " << note << '\n';
    write_table_csv(result.table, (fs::path(args.out_dir) / "table.csv").string());
    std::ostringstream notes;
    notes << "Simulated: " << objects.size() << " objects, " << args.config.touches_per_object << " touches each, seed "
          << args.config.seed << ", noise scale " << format_number(args.config.noise_scale) << ", perceived pose error "
          << format_number(100 * args.config.pose_error_m) << " cm per axis, detection within "
          << format_number(100 * args.config.metrics.detect_radius_m) << " cm. The seed's figures are from 43 touches "
          << "on a real robot (§4.7.1).";
    std::ostringstream tight;
    tight << "Detected within 2 cm (nearest contact of any frame):";
    for (const auto& c : args.config.configurations) {
      const auto [within, total] = detected_within(result.scores, c.name, 0.02);
      tight << " " << c.name << " " << within << "/" << total << ";";
    }
    std::vector<std::string> names;
    for (const auto& c : args.config.configurations) names.push_back(c.name);
    std::ostringstream kinds;
    kinds << "By touch: detected contacts in touches with one true contact / in touches with two or more (the "
             "force-torque and range generators are single-contact: of simultaneous contacts they explain one at best):";
    const auto one = summarize(touches_with(result.scores, false), names), more = summarize(touches_with(result.scores, true), names);
    for (std::size_t k = 0; k < names.size(); ++k)
      kinds << " " << names[k] << " " << one[k].detected << "/" << one[k].total << ", " << more[k].detected << "/" << more[k].total << ";";
    write_table_md(result.table, {notes.str(), tight.str(), kinds.str()}, (fs::path(args.out_dir) / "table.md").string());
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
  } catch (const OutputError& e) {
    std::cerr << "contactfuse experiment: " << e.what() << '\n';
    return 2;
  } catch (const Error& e) {  // a mesh that cannot be read, an object no approach reaches
    return usage_error("experiment", e.what());
  }
  std::cout << std::left << std::setw(22) << "configuration" << std::setw(18) << "detected" << std::setw(10) << "eps cm"
            << std::setw(10) << "sigma cm" << "false   seed: detected  eps cm\n";
  for (const TableRow& r : result.table) {
    std::ostringstream detected;
    detected << r.detected << "/" << r.total << " (" << std::fixed << std::setprecision(1) << 100 * r.detection_rate << "%)";
    const auto cm = [&](double v) {  // nothing detected: no ε or σ to show
      std::ostringstream f;
      if (r.detected) f << std::fixed << std::setprecision(2) << v;
      else f << "-";
      return f.str();
    };
    std::cout << std::setw(22) << r.configuration << std::setw(18) << detected.str() << std::setw(10) << cm(r.epsilon_cm)
              << std::setw(10) << cm(r.sigma_cm) << std::setw(8) << r.false_contacts;
    for (const SeedRow& s : kSeedTable)
      if (r.configuration == s.configuration)
        std::cout << "      " << s.detected << "/" << s.total << "     " << s.epsilon_cm;
    std::cout << '\n';
  }
  // The logs are generated, so a failure is ours or the config's: say which, never only the status.
  constexpr std::size_t kShown = 10;
  for (std::size_t i = 0; i < result.failure_messages.size() && i < kShown; ++i)
    std::cerr << "contactfuse experiment: " << result.failure_messages[i] << '\n';
  if (result.failure_messages.size() > kShown)
    std::cerr << "contactfuse experiment: ... and " << result.failure_messages.size() - kShown << " more messages\n";
  if (result.generator_failures > 0)
    std::cerr << "contactfuse experiment: " << result.generator_failures << " generator runs or records failed (exit status 1)\n";
  std::cerr << "contactfuse experiment: outputs in " << args.out_dir << "/ (table.csv, table.md, touches.csv, figure.svg, "
            << "hypotheses.ply, hypotheses.ot)\n";
  return result.generator_failures > 0 ? 1 : 0;
}

}  // namespace

Command add_experiment_command(CLI::App& app) {
  auto args = std::make_shared<ExperimentArgs>();
  CLI::App* verb = app.add_subcommand("experiment",
                                      "re-run the seed's touch experiment (Table 4.1) in simulation:\n"
                                      "touches, sensor logs, every configuration, the table and pictures");
  verb->footer(kFooter);
  verb->add_option("--robot", args->robot_dir, "robot description folder (docs/robot.md)")->type_name("DIR")->capture_default_str();
  verb->add_option("--objects", args->objects, "object names or OBJ paths, comma-separated")
      ->type_name("LIST")
      ->delimiter(',')
      ->default_str("box,cylinder,sprayer");
  verb->add_option("--rest", args->rest, "resting pose of each object: settle (as given, toppled until stable) or lowest")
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
  verb->add_option("--noise", args->config.noise_scale, "multiplies every sensor noise and fault rate, S >= 0")
      ->type_name("S")
      ->capture_default_str()
      ->check(number_in(0.0, 1000.0, false));
  verb->add_option("--pose-error", args->config.pose_error_m,
                   "sigma per axis of the perceived object pose the simulator uses, metres (the seed's 0.02); x --noise;\n"
                   "the simulator refines it on the camera's cloud first (simulator.refine; not in the (seed) rows)")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0, false));
  verb->add_option("--detect-radius", args->config.metrics.detect_radius_m,
                   "a true contact counts as detected within M metres")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(0.0, 10.0, true));
  verb->add_option("--config", args->config_path, "YAML run config of every row (data/config/defaults.yml)")->type_name("FILE");
  verb->add_option("--out", args->out_dir, "folder for the tables and pictures")->type_name("DIR")->capture_default_str();
  verb->add_option("--write-logs", args->write_logs, "also write every touch's sensor log and truth here")->type_name("DIR");
  add_threads_option(*verb, args->threads, "0");
  return [args] { return experiment(*args); };
}

}  // namespace contactfuse::cli
