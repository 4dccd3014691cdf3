// contactfuse — command-line entry: the verbs under one CLI11 app, the options they share, and the
// mapping of parse errors and exceptions to the documented exit statuses.
#include <fcntl.h>
#include <cerrno>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <limits>
#include <cmath>
#include <csignal>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/cli.hpp"
#include "contactfuse/export/space_export.hpp"
#include "util/text_format.hpp"

namespace contactfuse::cli {

// CLI11 reads integers with strtoll in base 0, so 010 would be 8 and 0x10 16, and it takes a sign
// and leading spaces: here a whole number is plain decimal digits. The text is rewritten in canonical
// form, which is what CLI11 then converts.
CLI::Validator whole_number_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        long long value = 0;
        const char* end = text.data() + text.size();
        const auto parsed = std::from_chars(text.data(), end, value);
        if (text.empty() || text[0] == '-' || parsed.ec != std::errc() || parsed.ptr != end || value < lo || value > hi)
          return "needs a whole number in " + range + ", got '" + text + "'";
        text = std::to_string(value);
        return {};
      },
      "");  // no description: the option's help says the range in words
}

namespace {

struct FileId {
  dev_t device;
  ino_t inode;
  friend bool operator==(const FileId&, const FileId&) = default;
};

// Only regular files have an identity here: writing to a pipe, a terminal or /dev/null destroys
// nothing read from it, and `fuse - < /dev/null > /dev/null` is a fine run.
std::optional<FileId> regular_file_id(const struct stat& s) {
  if (!S_ISREG(s.st_mode)) return std::nullopt;
  return FileId{s.st_dev, s.st_ino};
}

std::optional<FileId> regular_file_id(int fd) {
  struct stat s {};
  if (::fstat(fd, &s) != 0) return std::nullopt;
  return regular_file_id(s);
}

// "-" is standard input. stat() follows symlinks, so a link to the file is the file.
std::optional<FileId> regular_file_id(const std::string& path) {
  if (path == "-") return regular_file_id(STDIN_FILENO);
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) return std::nullopt;  // not there yet: nothing to destroy
  return regular_file_id(s);
}

}  // namespace

// A finite number in [lo, hi], or (lo, hi] when lo_open; hi may be infinite. CLI11 reads floating-point
// text with strtold and narrows it to double, which can round twice and so differ from the double
// the text names: the value is parsed here once, correctly rounded, and handed on as an exact
// hexadecimal float.
CLI::Validator number_in(double lo, double hi, bool lo_open) {
  const std::string range = (lo_open ? "(" : "[") + format_number(lo) + ", " +
                            (std::isinf(hi) ? std::string("inf)") : format_number(hi) + "]");
  return CLI::Validator(
      [lo, hi, lo_open, range](std::string& text) -> std::string {
        double value = 0.0;
        const char* end = text.data() + text.size();
        const auto parsed = std::from_chars(text.data(), end, value);
        if (parsed.ec != std::errc() || parsed.ptr != end || !std::isfinite(value) || value < lo ||
            (lo_open && value == lo) || value > hi)
          return "needs a number in " + range + ", got '" + text + "'";
        char hex[48];
        const auto written = std::to_chars(hex, hex + sizeof hex, std::fabs(value), std::chars_format::hex);
        text = (std::signbit(value) ? "-0x" : "0x") + std::string(hex, written.ptr);
        return {};
      },
      "");  // no description: the option's help says the range in words
}

void add_output_option(CLI::App& verb, std::string& output, const std::string& what) {
  verb.add_option("-o,--output", output, what + "; - (the default) is standard output")
      ->type_name("FILE")
      // -o=FILE is a file named "=FILE" to CLI11, as to getopt; nobody means that.
      ->check(CLI::Validator(
          [](std::string& path) -> std::string {
            if (!path.empty() && path[0] == '=')
              return "'" + path + "' starts with '=': write -o FILE or --output=FILE";
            return {};
          },
          ""));
}

void add_threads_option(CLI::App& verb, std::optional<int>& threads, const std::string& default_text) {
  // IntegratorConfig::validate() accepts [0, 1024]; the verbs still call it, so a drift shows.
  verb.add_option(
          "--threads", threads,
          "parallel threads N in [0, 1024], 0 = all cores; output never\ndepends on it (default: " + default_text + ")")
      ->type_name("N")
      ->check(whole_number_in(0, 1024));
}

void add_max_record_option(CLI::App& verb, std::size_t& max_record_bytes) {
  verb.add_option_function<std::size_t>(
          "--max-record-mib", [&max_record_bytes](const std::size_t& mib) { max_record_bytes = mib << 20; },
          "reject records (lines) longer than N MiB without parsing them,\nN in [1, 4096]")
      ->type_name("N")
      ->default_str(std::to_string(max_record_bytes >> 20))
      ->check(whole_number_in(1, 4096));
}

void add_log_output_options(CLI::App& verb, std::optional<std::string>& output_format, int& zstd_level,
                            const std::string& what_default) {
  verb.add_option("--output-format", output_format, "jsonl or cfl, whatever the output's name\n(" + what_default + ")")
      ->type_name("FORMAT")
      ->check(CLI::IsMember({"jsonl", "cfl"}));
  verb.add_option("--zstd", zstd_level,
                  "with .cfl output, compress each chunk with zstd at level L in [1, 19] where\n"
                  "it saves bytes (0: stored, so that clouds are used in place as read)")
      ->type_name("L")
      ->capture_default_str()
      ->check(whole_number_in(0, 19));
}

std::optional<std::string> log_output_format(const std::string& output, const std::optional<std::string>& output_format,
                                             std::optional<LogFormat> other, LogFormat& format) {
  const auto ends_with = [&](const char* tail) {
    const std::string t(tail);
    return output.size() >= t.size() && output.compare(output.size() - t.size(), t.size(), t) == 0;
  };
  if (output_format)
    format = *output_format == "cfl" ? LogFormat::kCfl : LogFormat::kJsonl;
  else if (ends_with(".cfl"))
    format = LogFormat::kCfl;
  else if (ends_with(".jsonl") || output == "-")
    format = LogFormat::kJsonl;
  else if (other)
    format = *other;
  else
    return "cannot tell the format of '" + output + "' from its name: give --output-format jsonl or cfl";
  if (format == LogFormat::kCfl && output == "-" && isatty(STDOUT_FILENO))
    return std::string("refusing to write a binary .cfl log to a terminal: give an output file or redirect");
  return std::nullopt;
}

void FrameOutputOptions::apply(TrackingConfig& config) const {
  if (events) config.enabled = true;
  if (track_radius_m) config.track_radius_m = *track_radius_m;
  if (move_threshold_m) config.move_threshold_m = *move_threshold_m;
  if (end_after_frames) config.end_after_frames = *end_after_frames;
}

void add_frame_output_options(CLI::App& verb, FrameOutputOptions& options) {
  const TrackingConfig defaults;
  verb.add_flag("--events", options.events,
                "track contacts across frames: each contact gains an \"id\", each frame\n"
                "\"events\" (started, moved, ended); docs/formats.md");
  verb.add_option("--track-radius", options.track_radius_m,
                  "a contact continues the nearest track within M metres (default " +
                      format_number(defaults.track_radius_m) + ")")
      ->type_name("M")
      ->check(number_in(0.0, std::numeric_limits<double>::infinity(), false));
  verb.add_option(
          "--end-after", options.end_after_frames,
          "a track ends after K frames without its contact (default " + std::to_string(defaults.end_after_frames) + ")")
      ->type_name("K")
      ->check(whole_number_in(1, 1000000));
  verb.add_option("--move-threshold", options.move_threshold_m,
                  "a moved event when a track is M metres from where it last reported\n(default " +
                      format_number(defaults.move_threshold_m) + ")")
      ->type_name("M")
      ->check(number_in(0.0, std::numeric_limits<double>::infinity(), false));
  verb.add_option("--save-space", options.save_space,
                  "after the last record, write the fused hypothesis space as PREFIX.ply\n"
                  "(point cloud, likelihood as colour) and PREFIX.ot (OctoMap ColorOcTree)")
      ->type_name("PREFIX");
}

int save_space_files(const std::string& verb, const FrameOutputOptions& options, const HypothesisSpace& space) {
  if (!options.save_space) return 0;
  try {
    const std::size_t n = write_space_ply(space, *options.save_space + ".ply");
    write_space_octomap(space, *options.save_space + ".ot");
    std::cerr << "contactfuse " << verb << ": hypothesis space (" << n << " voxels) written to " << *options.save_space
              << ".ply and " << *options.save_space << ".ot\n";
    return 0;
  } catch (const OutputError& e) {
    std::cerr << "contactfuse " << verb << ": " << e.what() << '\n';
    return 2;
  }
}

int usage_error(const std::string& verb, const std::string& message) {
  std::cerr << "contactfuse " << verb << ": " << message << "\n(see contactfuse " << verb << " --help)\n";
  return 2;
}

int commit_output(const std::string& verb, OutputFile& file) {
  if (const auto error = file.commit()) {
    std::cerr << "contactfuse " << verb << ": " << *error << '\n';
    return 2;
  }
  return 0;
}

std::optional<std::string> open_output(const std::string& output, const std::vector<ReadFile>& reads, OutputFile& file,
                                       std::ios::openmode mode) {
  const bool to_stdout = output == "-";
  if (const auto out = to_stdout ? regular_file_id(STDOUT_FILENO) : regular_file_id(output))
    for (const ReadFile& read : reads)
      if (regular_file_id(read.path) == out)
        return (to_stdout ? std::string("standard output") : "output '" + output + "'") + " is the same file as the " +
               read.what + (read.path == "-" ? " (standard input)" : " '" + read.path + "'") +
               ": refusing to write over a file being read; choose another output";
  if (to_stdout) return std::nullopt;
  return file.open(output, mode);
}

}  // namespace contactfuse::cli

namespace {

constexpr const char* kDescription =
    R"(contactfuse tells a robot where it is being touched: it fuses clouds of contact hypotheses from
every cue the robot has into one voxel hypothesis space and condenses it into contacts.)";

constexpr const char* kFooter =
    R"(Every verb has --help: what it reads and writes, its options with their units and defaults.
Options take their value as --opt VALUE or --opt=VALUE; -o FILE is --output FILE; - as an input
or output file is standard input or output. -o FILE appears when complete (written as
FILE.partial-PID, then renamed): to watch frames as they come, write to standard output.
Exit status: 0 ok, 1 some record rejected (or a generator failed), 2 usage or I/O error,
3 internal error.
Formats: docs/formats.md (fuse; .cfl binary logs, convert), docs/sensor_log.md (generate, run),
docs/robot.md (robot).)";

// CLI11's help with the usage line first, then what the verb does: what a user reads first.
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override {
    if (mode == CLI::AppFormatMode::Sub) return make_expanded(app);
    return make_usage(app, name) + '\n' + make_description(app) + make_positionals(app) + make_groups(app, mode) +
           make_subcommands(app, mode) + '\n' + make_footer(app);
  }
};

// The verb whose command line failed to parse, for the message's prefix; empty before any verb.
std::string failing_verb(const CLI::App& app) {
  const auto verbs = app.get_subcommands();
  return verbs.empty() ? std::string() : verbs.front()->get_name();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace contactfuse::cli;
  std::ios::sync_with_stdio(false);
  // A closed output pipe is a write error the verbs report (exit 2), not a silent death.
  std::signal(SIGPIPE, SIG_IGN);

  CLI::App app(kDescription, "contactfuse");
  auto formatter = std::make_shared<HelpFormatter>();
  formatter->column_width(26);
  formatter->label("Usage", "usage");
  formatter->label("Positionals", "Arguments");
  formatter->label("SUBCOMMAND", "VERB");
  formatter->label("OPTIONS", "options");
  formatter->label("REQUIRED", "(required)");
  app.formatter(formatter);
  app.footer(kFooter);
  app.set_help_flag("-h,--help", "print this help and exit");  // the verbs inherit it
  app.set_version_flag("--version", std::string("contactfuse ") + CONTACTFUSE_VERSION, "print the version and exit");
  // An option given twice takes its last value (one rule for every option of every verb).
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.require_subcommand(1);

  struct Verb {
    CLI::App* app;
    Command run;
  };
  std::vector<Verb> verbs;
  const auto add = [&](Command run) {
    CLI::App* verb = app.get_subcommands({}).back();  // each add_*_command adds one subcommand
    verb->group("Verbs");
    verbs.push_back({verb, std::move(run)});
  };
  add(add_fuse_command(app));
  add(add_convert_command(app));
  add(add_generate_command(app, false));
  add(add_generate_command(app, true));
  add(add_robot_command(app));
  add(add_experiment_command(app));
  CLI::App* help = app.add_subcommand("help", "this text, or a verb's (help VERB is VERB --help)");
  help->group("Verbs");
  std::string help_verb;
  help->add_option("VERB", help_verb, "a verb")->type_name("");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);  // the help of the verb given, on standard output; 0
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string verb = failing_verb(app);
    if (!verb.empty()) return usage_error(verb, e.what());
    if (argc < 2) {
      std::cerr << app.help();
      return 2;
    }
    // No verb parsed: CLI11 says a subcommand is required; what the user needs to hear is which
    // word it did not know.
    const std::vector<std::string> unknown = app.remaining();
    if (unknown.empty()) {
      std::cerr << "contactfuse: " << e.what();
    } else {
      const std::string& word = unknown.front();
      std::cerr << "contactfuse: unknown " << (word.size() > 1 && word[0] == '-' ? "option" : "verb") << " '" << word
                << "'";
    }
    std::cerr << "\n(see contactfuse --help)\n";
    return 2;
  }

  if (help->parsed()) {
    if (help_verb.empty()) {
      // Not app.help(): that gives the help of the verb parsed, here `help` itself.
      std::cout << formatter->make_help(&app, app.get_name(), CLI::AppFormatMode::Normal);
      return 0;
    }
    for (const Verb& v : verbs)
      if (v.app->get_name() == help_verb) {
        std::cout << v.app->help(app.get_name());
        return 0;
      }
    std::cerr << "contactfuse help: unknown verb '" << help_verb << "'\n(see contactfuse --help)\n";
    return 2;
  }
  try {
    for (const Verb& v : verbs)
      if (v.app->parsed()) return v.run();
  } catch (const std::exception& e) {
    // Bad input is handled per record; this is for what is left (out of memory, a broken invariant).
    std::cerr << "contactfuse: internal error: " << e.what() << '\n';
    return 3;
  }
  std::cerr << "contactfuse: internal error: no verb ran\n";  // require_subcommand(1) rules it out
  return 3;
}
