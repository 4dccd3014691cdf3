// One log's entry of a batch summary, written and read back: the summary's lines and the journal's
// (docs/batch.md, "Summary files" and "Resuming"), and the receipt that lets a later run trust an
// output it did not write.
// Thread-safety: pure functions.
#pragma once

#include <optional>
#include <string>

#include "contactfuse/streams/batch_run.hpp"

namespace contactfuse::batch {

/// The entry as one JSON object on one line; `output` relative to the output folder.
[[nodiscard]] std::string entry_json(const BatchLogResult& result);

/// entry_json read back: the result with `output` made a path inside `out_dir` again, or why the text
/// is not an entry (a missing or ill-typed field, a status its counts do not give).
[[nodiscard]] std::optional<BatchLogResult> parse_entry(const std::string& text, const std::string& out_dir,
                                                        std::string& why);

/// The first line of a journal, and its fingerprint read back (nullopt when the line is not a header).
[[nodiscard]] std::string journal_header(const std::string& fingerprint, LogShard shard);
[[nodiscard]] std::optional<std::string> parse_journal_header(const std::string& line);

/// The log's size and modification time into `receipt` (false when it cannot be stat'ed).
bool stat_log(const std::string& log, OutputReceipt& receipt);
/// The frames file's size and XXH3-64 into `receipt`, or why it cannot be read.
[[nodiscard]] std::optional<std::string> hash_frames(const std::string& frames, OutputReceipt& receipt);

/// Why an earlier entry cannot stand for this run's output of its log, or nullopt when it can: a final
/// status with an output, the log as recorded, the frames file as recorded.
[[nodiscard]] std::optional<std::string> verify_entry(const BatchLogResult& entry);

/// "0123456789abcdef": the hash as 16 lower-case hex digits.
[[nodiscard]] std::string hex64(std::uint64_t value);

}  // namespace contactfuse::batch
