// contactfuse CLI: the verbs (one file each) and what they share (main.cpp). CLI11 parses the command
// line; a verb's file declares its options and help, and its Command does the work once parsing is done.
#pragma once

#include <cstddef>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "contactfuse/core/contact_tracker.hpp"
#include "contactfuse/core/hypothesis_space.hpp"
#include "contactfuse/streams/log_input.hpp"
#include "util/whole_file.hpp"

namespace CLI {
class App;
class Validator;
}  // namespace CLI

namespace contactfuse::cli {

/// A verb's work, run once the whole command line has parsed. Returns the exit status: 0 ok, 1 some
/// record rejected (or a generator failed), 2 usage or I/O error; main() adds 3 for an internal error.
using Command = std::function<int()>;

Command add_fuse_command(CLI::App& app);
/// `generate` (run false) or `run` (generate and fuse in one process).
Command add_generate_command(CLI::App& app, bool run);
Command add_robot_command(CLI::App& app);
Command add_experiment_command(CLI::App& app);

// The options several verbs have are declared here once, so that they mean the same in each.

/// -o, --output FILE; "-" (the default) is standard output. `what` says what goes there.
void add_output_option(CLI::App& verb, std::string& output, const std::string& what);
/// --threads N, N in [0, 1024] as the library accepts it, 0 = all cores. `default_text` says what
/// applies when it is not given.
void add_threads_option(CLI::App& verb, std::optional<int>& threads, const std::string& default_text);
/// --max-record-mib N, N in [1, 4096]: sets `max_record_bytes` (its value is the default shown).
void add_max_record_option(CLI::App& verb, std::size_t& max_record_bytes);

/// What -o writes when it is a log (convert, generate): --output-format jsonl|cfl, and --zstd L in
/// [0, 19] for .cfl output. `what_default` ends the format option's help.
void add_log_output_options(CLI::App& verb, std::optional<std::string>& output_format, int& zstd_level,
                            const std::string& what_default);
/// The format -o gets: --output-format when given, else by the name: "X.cfl" is .cfl, "-" and "X.jsonl"
/// are JSON Lines, another name is `other` (nothing: the caller refuses it). Refuses (returns the
/// reason) a .cfl log for standard output on a terminal.
std::optional<std::string> log_output_format(const std::string& output, const std::optional<std::string>& output_format,
                                             std::optional<LogFormat> other, LogFormat& format);

/// A finite number in [lo, hi], or (lo, hi] when lo_open (hi may be infinite), parsed once and
/// correctly rounded (CLI11's own reading can round twice).
CLI::Validator number_in(double lo, double hi, bool lo_open);
/// A plain decimal whole number in [lo, hi] (no sign, no 0x, no octal).
CLI::Validator whole_number_in(long long lo, long long hi);

/// What fuse and run add to their frames: --events, --track-radius M, --end-after K,
/// --move-threshold M (contact tracking), and --save-space PREFIX (the final hypothesis space).
struct FrameOutputOptions {
  bool events = false;
  std::optional<double> track_radius_m, move_threshold_m;
  std::optional<int> end_after_frames;
  std::optional<std::string> save_space;  ///< PREFIX: PREFIX.ply and PREFIX.ot
  /// Writes what was given over `config` (a run config's values, or the defaults).
  void apply(TrackingConfig& config) const;
};
void add_frame_output_options(CLI::App& verb, FrameOutputOptions& options);
/// With --save-space, writes the space as PREFIX.ply and PREFIX.ot and says so on standard error.
/// Returns 0, or 2 (after a message) when a file cannot be written.
int save_space_files(const std::string& verb, const FrameOutputOptions& options, const HypothesisSpace& space);

/// Prints "contactfuse VERB: message" and where help is on standard error; returns 2.
int usage_error(const std::string& verb, const std::string& message);

/// A file a verb reads: what it is ("input", "config", ...) and its path ("-" is standard input).
struct ReadFile {
  std::string what, path;
};

/// An -o FILE as it is written: whole or not at all (util/whole_file.hpp); closed for standard output.
using OutputFile = WholeFile;

/// Opens `output` for writing into `file`; "-" leaves `file` closed (standard output). An output that
/// is the same regular file as one of `reads` (same device and inode: a symlink or hard link to it
/// counts) is refused before anything is opened, as is standard output when it is one: writing it
/// would replace a file the verb has yet to read. Returns the reason when the output cannot be used.
std::optional<std::string> open_output(const std::string& output, const std::vector<ReadFile>& reads, OutputFile& file,
                                       std::ios::openmode mode = std::ios::out);
/// file.commit(); on failure prints "contactfuse VERB: reason" and returns 2, else 0.
int commit_output(const std::string& verb, OutputFile& file);

Command add_convert_command(CLI::App& app);

}  // namespace contactfuse::cli
