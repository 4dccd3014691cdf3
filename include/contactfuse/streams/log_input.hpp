// contactfuse — a log opened for reading, whichever of its formats it is in: JSON Lines, the .cfl
// binary format (docs/formats.md, "Binary logs"), or a ROS 1 bag (a sensor log through a topic map,
// docs/ros.md), recognised by its first bytes, not its name.
//
//   LogInput log = LogInput::open("clouds.cfl");          or "clouds.jsonl", or "-" for standard input
//   FuseStats s = fuse_log(log, std::cout, std::cerr, integrator);         (fuse_stream.hpp)
//   GenerateStats g = generate_log(log, out, err, sensors, generators, nullptr);   (generate_stream.hpp)
//
// A .cfl log, a file or a pipe, is read chunk by chunk (a file ahead in 256 KiB blocks, up to its size
// when opened): a stored cloud reaches the integrator as it lies in the chunk read, without a copy. A
// JSON Lines log is streamed record by record.
// Thread-safety: one LogInput, one thread at a time.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {

/// Records (lines, chunks) longer than this are rejected without being parsed (`--max-record-mib`).
inline constexpr std::size_t kDefaultMaxRecordBytes = std::size_t{64} << 20;

/// What a log holds: hypothesis clouds (`fuse` input) or sensor records (`generate` and `run` input).
enum class LogContent { kClouds, kSensors };
/// How a log is written. A ROS bag is input only (generate, run, convert), and must be a file.
enum class LogFormat { kJsonl, kCfl, kRosBag };

[[nodiscard]] const char* to_string(LogContent content);  ///< "hypothesis-cloud log", "sensor log"

class LogInput {
 public:
  /// Opens `path` ("-": standard input). Throws InputError naming it when it cannot be opened or read,
  /// or is a .cfl log of a newer format version. A damaged .cfl log opens: the damage is reported
  /// when it is read.
  static LogInput open(const std::string& path, std::size_t max_record_bytes = kDefaultMaxRecordBytes);
  ~LogInput();
  LogInput(LogInput&&) noexcept;
  LogInput& operator=(LogInput&&) noexcept;

  [[nodiscard]] const std::string& name() const;  ///< the path, or "<stdin>": what messages say
  [[nodiscard]] LogFormat format() const;
  /// A .cfl log's content, as its file header says (kClouds when the header is damaged).
  [[nodiscard]] LogContent cfl_content() const;
  /// True when reading a JSON Lines log failed (not at a bad record: the stream itself).
  [[nodiscard]] bool read_failed() const;
  /// Why the named file read is not the one opened any more (it grew, shrank, was rewritten, replaced
  /// or removed meanwhile), or nullopt; always nullopt for standard input, pipes and devices. Callers
  /// keep no output of a log that changed under them.
  [[nodiscard]] std::optional<std::string> changed_while_read() const;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  explicit LogInput(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse
