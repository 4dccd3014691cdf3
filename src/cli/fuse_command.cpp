// `contactfuse fuse`: its options and help (the work is in fuse_stream).
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/cli.hpp"
#include "contactfuse/core/voxel_grid.hpp"
#include "contactfuse/streams/fuse_stream.hpp"
#include "util/text_format.hpp"

namespace contactfuse::cli {
namespace {

constexpr const char* kFooter = R"(Input records, one JSON object a line (blank lines are skipped):
  {"sources": ["tactile", "force_torque"]}      optional, usually first: sources frames wait for from here on
  {"t": 0.25, "source": "force_torque", "type": "regular",
   "points": [[x, y, z], ...], "likelihood": [p, ...] or p, "force": [[fx, fy, fz], ...]}
      a hypothesis cloud: t in seconds (log time, never decreasing), points in metres,
      likelihoods in [0, 1]; "type" is regular (default), support or null; "force" is optional;
      "replace": true removes the source's earlier entries first (its newest cloud is its belief)
  {"t": 0.30, "source": "tactile", "detach": true}   stop waiting for a source; its entries go

Fusion (semantics v2): points of one cloud in the same voxel merge (likelihood min(1, sum), force
weighted mean); a cloud replaces its source's entry in each of its voxels; entries older than the
timeout expire before each cloud and at each frame; a null entry deletes the other entries of its
voxel, and no regular or support entry is stored there while it lasts; H = 1 - prod(1 - p) over
a voxel's entries (Eq. 4.14); a voxel is a candidate when it has a regular entry and no null entry.

Output, one JSON line per frame, contacts by descending mass (printed without spaces):
  {"t":0.25,"contacts":[{"position":[x,y,z],"sigma":s,"mass":m,"likelihood":l,"voxels":n,
                         "sources":["..."],"force":[fx,fy,fz]}]}
  position = sum(H c) / sum(H) over voxel centres c, sigma = RMS distance to it (H-weighted),
  mass = sum(H), likelihood = max(H); force only when an input carried force.

A bad record (malformed JSON, missing or mistyped field, NaN or infinite value, likelihood outside
[0, 1], lengths that disagree, time going backwards, coordinate outside the grid, repeated or unknown
field) is reported on standard error as INPUT:LINE: reason, skipped, and changes nothing. A summary
goes to standard error.
A .cfl log (contactfuse convert) gives the same frames. Its records are chunks, reported as
INPUT: chunk N (byte O): reason; a truncated or corrupted one is fused up to the damage, which is
reported as INPUT: byte O, chunk N: why (exit status 1).
Exit status: 0 all records accepted, 1 some rejected, 2 usage or I/O error, 3 internal error.
Full format reference: docs/formats.md.)";

struct FuseArgs {
  std::string input, output = "-";
  IntegratorConfig config;
  std::optional<int> threads;
  FrameOutputOptions frame_output;
  FuseStreamOptions stream;
};

int fuse(FuseArgs& args) {
  IntegratorConfig& config = args.config;
  args.frame_output.apply(config.tracking);
  config.threads = args.threads.value_or(0);
  try {
    config.validate();  // the library has the last word on its ranges; the option checks mirror it
  } catch (const InputError& e) {
    return usage_error("fuse", e.what());
  }

  std::optional<LogInput> log;
  try {
    log.emplace(LogInput::open(args.input, args.stream.max_record_bytes));
  } catch (const InputError& e) {
    return usage_error("fuse", e.what());
  }
  OutputFile out_file;
  if (const auto error = open_output(args.output, {{"input", args.input}}, out_file))
    return usage_error("fuse", *error);
  std::ostream& out = out_file.is_open() ? static_cast<std::ostream&>(out_file.stream()) : std::cout;

  Integrator integrator(config);
  FuseStats stats;
  try {
    stats = fuse_log(*log, out, std::cerr, integrator, args.stream);
  } catch (const InputError& e) {  // a .cfl sensor log
    return usage_error("fuse", e.what());
  }
  if (stats.write_failed || !out) {
    std::cerr << "contactfuse fuse: write error on '" << (out_file.is_open() ? args.output : "<stdout>") << "'"
              << (out_file.is_open() ? write_failure_reason(args.output) : "") << " after " << stats.frames
              << " frames; stopped at record " << stats.records << '\n';
    return 2;
  }
  if (log->read_failed()) {
    std::cerr << "contactfuse fuse: read error on '" << args.input << "' after line " << stats.records << " ("
              << stats.frames << " frames" << (out_file.is_open() ? "; the output file is not kept" : " written")
              << ")\n";
    return 2;
  }
  if (const auto changed = log->changed_while_read()) {
    std::cerr << "contactfuse fuse: " << *changed << (out_file.is_open() ? " (the output file is not kept)" : "")
              << '\n';
    return 2;
  }
  if (const int status = commit_output("fuse", out_file)) return status;

  if (const int status = save_space_files("fuse", args.frame_output, integrator.space())) return status;
  std::cerr << "contactfuse fuse: " << stats.records << " records read, " << stats.rejected << " rejected, "
            << stats.frames << " frames written";
  if (stats.failed_frames > 0) std::cerr << "; " << stats.failed_frames << " frames lost to memory";
  if (stats.pending_clouds > 0)
    std::cerr << "; " << stats.pending_clouds << " clouds after the last frame completed no frame";
  if (stats.frames_dropping_contacts > 0)
    std::cerr << "; " << stats.frames_dropping_contacts << " frames had more than " << config.condensation.max_contacts
              << " contacts and left out their " << stats.contacts_dropped
              << " least massive (--max-contacts; \"contacts_dropped\" in those frames)";
  if (stats.damaged) std::cerr << "; the log is damaged: it was read up to the damage reported above";
  std::cerr << '\n';
  return stats.rejected > 0 || stats.failed_frames > 0 || stats.damaged ? 1 : 0;
}

}  // namespace

Command add_fuse_command(CLI::App& app) {
  auto args = std::make_shared<FuseArgs>();
  IntegratorConfig& config = args->config;
  CLI::App* verb = app.add_subcommand("fuse",
                                      "fuse hypothesis clouds (JSON Lines or .cfl) into frames of contacts,\n"
                                      "one frame each time every active source has delivered a cloud");
  verb->footer(kFooter);
  verb->add_option("INPUT", args->input,
                   "JSON Lines file of records (below), or the same as a .cfl binary log\n(contactfuse convert; "
                   "recognised by its first bytes), or - for standard input")
      ->required()
      ->type_name("");
  add_output_option(*verb, args->output, "where frames go");
  verb->add_option(
          "--voxel", config.voxel_size_m,
          "voxel edge in metres, in [" + format_number(kMinVoxelSizeM) + ", " + format_number(kMaxVoxelSizeM) + "]")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(kMinVoxelSizeM, kMaxVoxelSizeM, false));
  verb->add_option("--timeout", config.timeout_s, "entries older than the newest time minus S seconds expire, S >= 0")
      ->type_name("S")
      ->capture_default_str()
      ->check(number_in(0.0, std::numeric_limits<double>::infinity(), false));

  const std::string names = std::string(to_string(CondensationMethod::kCluster)) + ", " +
                            to_string(CondensationMethod::kCentroid) + " or " +
                            to_string(CondensationMethod::kThreshold);
  verb->add_option_function<std::string>(
          "--method",
          [&config](const std::string& name) {  // the validator below has checked the name
            (void)parse_condensation_method(name, config.condensation.method);
          },
          std::string("condensation: ") + to_string(CondensationMethod::kCluster) +
              " (a contact per 26-connected cluster of voxels),\n" + to_string(CondensationMethod::kCentroid) +
              " (one contact from all) or " + to_string(CondensationMethod::kThreshold) + " (a contact per voxel)")
      ->type_name("NAME")
      ->default_str(to_string(config.condensation.method))
      ->check(CLI::Validator(
          [names](std::string& name) -> std::string {
            CondensationMethod method;
            return parse_condensation_method(name, method) ? std::string()
                                                           : "must be " + names + ", got '" + name + "'";
          },
          ""));
  verb->add_option("--threshold", config.condensation.threshold,
                   "keep voxels with fused likelihood H >= T, T in (0, 1]\n(default " +
                       format_number(default_threshold(CondensationMethod::kCluster)) + " for cluster and centroid, " +
                       format_number(default_threshold(CondensationMethod::kThreshold)) + " for threshold)")
      ->type_name("T")
      ->check(number_in(0.0, 1.0, true));
  verb->add_option("--merge-radius", config.condensation.merge_radius_m,
                   "cluster: clusters whose centroids lie within M metres are one contact\n"
                   "(0 = the seed's 26-connected clusters alone; `run` configs use 0.03)")
      ->type_name("M")
      ->capture_default_str()
      ->check(number_in(0.0, 10.0, false));
  verb->add_option("--max-contacts", config.condensation.max_contacts,
                   "contacts a frame reports, in [1, 2^32]: the most massive; the frame's\n"
                   "\"contacts_dropped\" counts the rest")
      ->type_name("N")
      ->capture_default_str()
      ->check(whole_number_in(1, 1LL << 32));
  add_frame_output_options(*verb, args->frame_output);
  verb->add_option("--max-voxels", config.limits.max_voxels,
                   "voxels the space may hold, in [1, 2^32 - 2]; a cloud that would pass\nit is rejected (named, "
                   "counted) and the log goes on")
      ->type_name("N")
      ->capture_default_str()
      ->check(whole_number_in(1, static_cast<long long>(HypothesisSpaceLimits::kMostVoxels)));
  verb->add_option("--max-cloud-points", config.limits.max_cloud_points,
                   "points a cloud may have, in [1, 2^40]; a larger one is rejected\n(limits: RELIABILITY.md)")
      ->type_name("N")
      ->capture_default_str()
      ->check(whole_number_in(1, 1LL << 40));
  add_threads_option(*verb, args->threads, "0");
  add_max_record_option(*verb, args->stream.max_record_bytes);
  return [args] { return fuse(*args); };
}

}  // namespace contactfuse::cli
