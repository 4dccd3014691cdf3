#include "cli/fuse_command.hpp"

#include <charconv>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

#include "fuse_stream.hpp"

namespace contactfuse::cli {

const char* const kFuseHelp = R"(usage: contactfuse fuse INPUT [-o OUTPUT] [options]

Fuses clouds of contact hypotheses into a voxel hypothesis space and condenses it into contacts,
one frame each time every active source has delivered a cloud.

  INPUT                 JSON Lines file of records, or - for standard input
  -o, --output OUTPUT   where frames go (default: standard output)
  --voxel M             voxel edge in metres (default 0.005)
  --timeout S           entries older than the newest time minus S seconds expire (default 1.0)
  --method NAME         condensation: cluster (default), centroid or threshold
  --threshold T         keep voxels with fused likelihood H >= T, T in (0, 1]
                        (default 0.1 for cluster and centroid, 0.6 for threshold)
  --threads N           parallel threads, 0 = all cores (default 0); output never depends on it
  --max-record-mib N    reject records longer than N MiB without parsing them (default 64)
  -h, --help            this text

Input records, one JSON object a line (blank lines are skipped):
  {"sources": ["tactile", "force_torque"]}      optional, usually first: sources frames wait for from here on
  {"t": 0.25, "source": "force_torque", "type": "regular",
   "points": [[x, y, z], ...], "likelihood": [p, ...] or p, "force": [[fx, fy, fz], ...]}
      a hypothesis cloud: t in seconds (log time, never decreasing), points in metres,
      likelihoods in [0, 1]; "type" is regular (default), support or null; "force" is optional
  {"t": 0.30, "source": "tactile", "detach": true}   stop waiting for a source

Fusion: points of one cloud in the same voxel merge (likelihood min(1, sum), force weighted mean);
a cloud replaces its source's entries in its voxels; H = 1 - prod(1 - p) over a voxel's entries
(Eq. 4.14); a voxel is a candidate when it has a regular entry and no null entry.

Output, one JSON line per frame, contacts by descending mass (printed without spaces):
  {"t":0.25,"contacts":[{"position":[x,y,z],"sigma":s,"mass":m,"likelihood":l,"voxels":n,
                         "sources":["..."],"force":[fx,fy,fz]}]}
  position = sum(H c) / sum(H) over voxel centres c, sigma = RMS distance to it (H-weighted),
  mass = sum(H), likelihood = max(H); force only when an input carried force.

A bad record (malformed JSON, missing or mistyped field, NaN or infinite value, likelihood outside
[0, 1], lengths that disagree, time going backwards, coordinate outside the grid, repeated or unknown
field) is reported on standard error as INPUT:LINE: reason, skipped, and changes nothing. A summary
goes to standard error.
Exit status: 0 all records accepted, 1 some rejected, 2 usage or I/O error, 3 internal error.
Full format reference: docs/formats.md.
)";

namespace {

int usage_error(const std::string& message) {
  std::cerr << "contactfuse fuse: " << message << "\n(see contactfuse fuse --help)\n";
  return 2;
}

template <class T>
bool parse_value(std::string_view text, T& out) {
  const auto result = std::from_chars(text.data(), text.data() + text.size(), out);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

}  // namespace

int fuse_command(int argc, char** argv) {
  IntegratorConfig config;
  FuseStreamOptions stream_options;
  std::optional<std::string> input, output;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kFuseHelp;
      return 0;
    }
    std::optional<std::string> inline_value;
    if (arg.rfind("--", 0) == 0) {
      if (const auto eq = arg.find('='); eq != std::string::npos) inline_value = arg.substr(eq + 1), arg.resize(eq);
    }
    const auto value = [&]() -> std::optional<std::string> {
      if (inline_value) return inline_value;
      if (i + 1 < argc) return std::string(argv[++i]);
      return std::nullopt;
    };
    if (arg == "-o" || arg == "--output" || arg == "--voxel" || arg == "--timeout" || arg == "--method" ||
        arg == "--threshold" || arg == "--threads" || arg == "--max-record-mib") {
      const std::optional<std::string> v = value();
      if (!v) return usage_error("option " + arg + " needs a value");
      if (arg == "-o" || arg == "--output") {
        output = *v;
      } else if (arg == "--voxel") {
        if (!parse_value(*v, config.voxel_size_m)) return usage_error("--voxel needs a number, got '" + *v + "'");
      } else if (arg == "--timeout") {
        if (!parse_value(*v, config.timeout_s)) return usage_error("--timeout needs a number, got '" + *v + "'");
      } else if (arg == "--method") {
        if (!parse_condensation_method(*v, config.condensation.method))
          return usage_error("--method must be cluster, centroid or threshold, got '" + *v + "'");
      } else if (arg == "--threshold") {
        double t = 0.0;
        if (!parse_value(*v, t)) return usage_error("--threshold needs a number, got '" + *v + "'");
        config.condensation.threshold = t;
      } else if (arg == "--threads") {
        if (!parse_value(*v, config.threads)) return usage_error("--threads needs a whole number, got '" + *v + "'");
      } else if (arg == "--max-record-mib") {
        std::size_t mib = 0;
        if (!parse_value(*v, mib) || mib == 0 || mib > 4096)
          return usage_error("--max-record-mib needs a whole number in [1, 4096], got '" + *v + "'");
        stream_options.max_record_bytes = mib << 20;
      }
    } else if (arg != "-" && arg.rfind('-', 0) == 0) {
      return usage_error("unknown option '" + arg + "'");
    } else if (!input) {
      input = arg;
    } else {
      return usage_error("more than one INPUT given ('" + *input + "' and '" + arg + "')");
    }
  }
  if (!input) return usage_error("missing INPUT (a JSON Lines file, or - for standard input)");
  try {
    config.validate();
  } catch (const InputError& e) {
    return usage_error(e.what());
  }

  std::ifstream file;
  if (*input != "-") {
    file.open(*input);
    if (!file) return usage_error("cannot open input '" + *input + "'");
  }
  std::ofstream out_file;
  if (output && *output != "-") {
    out_file.open(*output);
    if (!out_file) return usage_error("cannot open output '" + *output + "' for writing");
  }
  std::istream& in = *input == "-" ? std::cin : file;
  std::ostream& out = out_file.is_open() ? static_cast<std::ostream&>(out_file) : std::cout;

  Integrator integrator(config);
  const FuseStats stats =
      fuse_stream(in, *input == "-" ? "<stdin>" : *input, out, std::cerr, integrator, stream_options);
  if (stats.write_failed || !out) {
    std::cerr << "contactfuse fuse: write error on '" << output.value_or("<stdout>") << "' after " << stats.frames
              << " frames; stopped at record " << stats.records << '\n';
    return 2;
  }
  if (in.bad()) {
    std::cerr << "contactfuse fuse: read error on '" << *input << "' after line " << stats.records << " ("
              << stats.frames << " frames written)\n";
    return 2;
  }

  std::cerr << "contactfuse fuse: " << stats.records << " records read, " << stats.rejected << " rejected, "
            << stats.frames << " frames written";
  if (stats.failed_frames > 0) std::cerr << "; " << stats.failed_frames << " frames lost to memory";
  if (stats.pending_clouds > 0)
    std::cerr << "; " << stats.pending_clouds << " clouds after the last frame completed no frame";
  std::cerr << '\n';
  return stats.rejected > 0 || stats.failed_frames > 0 ? 1 : 0;
}

}  // namespace contactfuse::cli
