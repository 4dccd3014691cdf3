// `contactfuse convert IN OUT`: JSON Lines ↔ .cfl, for hypothesis-cloud logs and sensor logs, lossless.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/cli.hpp"
#include "contactfuse/ros/bag_topics.hpp"
#include "contactfuse/streams/convert_stream.hpp"

namespace contactfuse::cli {
namespace {

constexpr const char* kFooter =
    R"X(IN is read as what it is: a .cfl log when it starts with the .cfl magic, else JSON Lines. OUT's
format is its extension's (.cfl or .jsonl); - (standard output) is JSON Lines unless --output-format
says cfl; another name needs --output-format. OUT appears when complete (written as
OUT.partial-PID, then renamed). A JSONL log is a hypothesis-cloud log (fuse input) when its first
record has "sources" or "source", else a sensor log (generate and run input); --kind says which
when the first record does not tell.

Lossless: JSONL -> .cfl -> JSONL gives back every record with the same values, every number bit for
bit (a cloud's likelihood shared by all its points may come back as the one number, defaults such as
"replace": false are left out), and .cfl -> JSONL -> .cfl gives the same file. Records are checked as records (fields, types, lengths),
not against a robot or the fusion rules: fuse and run still check values.

A ROS bag (IN only; it must be a file) becomes a sensor log: its mapped topics' messages in stamp
order, each as the record its sensor reads (docs/ros.md); topics the map does not name are listed
once and not read.

A bad record is reported as IN:LINE: reason (IN: chunk N (byte O): reason for a .cfl input, IN:
message N on TOPIC: reason for a bag) and left out; a damaged .cfl input is converted up to the damage, reported as IN: byte O, chunk N: why.
Exit status: 0 every record converted, 1 some left out or a damaged input, 2 usage or I/O error.
Format: docs/formats.md, "Binary logs (.cfl)".)X";

struct ConvertArgs {
  std::string input, output;
  std::optional<std::string> output_format, topics_path;
  ConvertOptions options;
  std::size_t max_record_bytes = kDefaultMaxRecordBytes;
};

int convert(ConvertArgs& args) {
  ConvertOptions& options = args.options;
  if (const auto error = log_output_format(args.output, args.output_format, std::nullopt, options.output_format))
    return usage_error("convert", *error);

  std::optional<LogInput> in;
  try {
    in.emplace(LogInput::open(args.input, args.max_record_bytes));
  } catch (const InputError& e) {
    return usage_error("convert", e.what());
  }
  std::vector<ReadFile> reads = {{"input", args.input}};
  if (in->format() == LogFormat::kRosBag) {
    if (!args.topics_path)
      return usage_error("convert",
                         "input '" + args.input +
                             "' is a ROS bag: give --topics FILE, the map of its topics to the sensors (docs/ros.md)");
    try {
      options.bag_topics = load_bag_topic_map(*args.topics_path);
    } catch (const ConfigError& e) {
      return usage_error("convert", e.what());
    }
    reads.push_back({"topic map", *args.topics_path});
  } else if (args.topics_path) {
    std::cerr << "contactfuse convert: warning: --topics is for ROS bags; '" << args.input
              << "' is not one, so it is not read\n";
  }
  OutputFile out_file;
  if (const auto error = open_output(args.output, reads, out_file, std::ios::binary))
    return usage_error("convert", *error);
  std::ostream& out = out_file.is_open() ? static_cast<std::ostream&>(out_file.stream()) : std::cout;

  ConvertStats stats;
  try {
    stats = convert_log(*in, out, std::cerr, options);
  } catch (const InputError& e) {  // a bag that cannot be read
    return usage_error("convert", e.what());
  }
  if (stats.write_failed) {
    std::cerr << "contactfuse convert: write error on '" << (out_file.is_open() ? args.output : "<stdout>") << "'"
              << (out_file.is_open() ? write_failure_reason(args.output) : "") << " after record " << stats.records
              << '\n';
    return 2;
  }
  if (in->read_failed()) {
    std::cerr << "contactfuse convert: read error on '" << args.input << "' after record " << stats.records << '\n';
    return 2;
  }
  if (const auto changed = in->changed_while_read()) {
    std::cerr << "contactfuse convert: " << *changed << (out_file.is_open() ? " (the output file is not kept)" : "")
              << '\n';
    return 2;
  }
  if (const int status = commit_output("convert", out_file)) return status;
  std::cerr << "contactfuse convert: " << stats.records << " records";
  if (stats.content) std::cerr << " of a " << to_string(*stats.content);
  std::cerr << " read, " << stats.records - stats.rejected << " written as "
            << (options.output_format == LogFormat::kCfl ? ".cfl" : "JSON Lines") << ", " << stats.rejected
            << " left out";
  if (stats.damaged) std::cerr << "; the input is damaged: it was converted up to the damage reported above";
  std::cerr << '\n';
  return stats.rejected > 0 || stats.damaged ? 1 : 0;
}

}  // namespace

Command add_convert_command(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* verb = app.add_subcommand("convert",
                                      "convert a log between JSON Lines and the .cfl binary format,\n"
                                      "losslessly (hypothesis-cloud logs and sensor logs)");
  verb->footer(kFooter);
  verb->add_option("IN", args->input,
                   "the log to read: JSON Lines, .cfl or a ROS bag (--topics), or - for standard input")
      ->required()
      ->type_name("");
  verb->add_option("OUT", args->output,
                   "the log to write: its extension (.cfl, .jsonl) picks the format; - is standard output")
      ->required()
      ->type_name("");
  verb->add_option_function<std::string>(
          "--kind",
          [args](const std::string& k) {
            args->options.content = k == "clouds" ? LogContent::kClouds : LogContent::kSensors;
          },
          "clouds (fuse input) or sensors (generate and run input): what a JSON Lines\nIN is, when its first record "
          "does not say")
      ->type_name("KIND")
      ->check(CLI::IsMember({"clouds", "sensors"}));
  verb->add_option(
          "--topics", args->topics_path,
          "IN a ROS bag: the topic map that makes its messages sensor records\n(docs/ros.md); OUT is then a sensor log")
      ->type_name("FILE");
  add_log_output_options(*verb, args->output_format, args->options.zstd_level, "default: by OUT's name");
  add_max_record_option(*verb, args->max_record_bytes);
  return [args] { return convert(*args); };
}

}  // namespace contactfuse::cli
