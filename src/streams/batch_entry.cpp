#include "streams/batch_entry.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>
#include <xxhash.h>

#include "contactfuse/core/errors.hpp"
#include "util/text_format.hpp"

namespace contactfuse {
namespace fs = std::filesystem;
using nlohmann::json;

namespace batch {

std::string hex64(std::uint64_t value) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, value >>= 4) out[static_cast<std::size_t>(i)] = kDigits[value & 15u];
  return out;
}

std::string entry_json(const BatchLogResult& r) {
  const OutputReceipt& k = r.receipt;
  return std::string("{\"log\": ") + json_quoted(r.log) +
         ", \"output\": " + json_quoted(r.output.empty() ? std::string() : fs::path(r.output).filename().string()) +
         ", \"status\": " + json_quoted(r.status()) + ", \"records\": " + std::to_string(r.stats.records) +
         ", \"rejected\": " + std::to_string(r.stats.rejected) +
         ", \"sensor_frames\": " + std::to_string(r.stats.sensor_frames) +
         ", \"frames\": " + std::to_string(r.stats.frames) + ", \"failures\": " + std::to_string(r.stats.failures) +
         ", \"damaged\": " + (r.stats.damaged ? "true" : "false") + ", \"error\": " + json_quoted(r.error) +
         ", \"frames_dropping_contacts\": " + std::to_string(r.stats.frames_dropping_contacts) +
         ", \"contacts_dropped\": " + std::to_string(r.stats.contacts_dropped) +
         ", \"log_bytes\": " + std::to_string(k.log_bytes) + ", \"log_mtime_ns\": " + std::to_string(k.log_mtime_ns) +
         ", \"frames_bytes\": " + std::to_string(k.frames_bytes) +
         ", \"frames_xxh3\": " + json_quoted(r.output.empty() ? std::string() : hex64(k.frames_xxh3)) + "}";
}

std::optional<BatchLogResult> parse_entry(const std::string& text, const std::string& out_dir, std::string& why) {
  const json e = json::parse(text, nullptr, false);
  if (e.is_discarded() || !e.is_object()) {
    why = "not a JSON object";
    return std::nullopt;
  }
  BatchLogResult r;
  std::string status, output, hash;
  // Field by field, so that the note names the one that is wrong.
  const auto text_field = [&](const char* key, std::string& out) {
    const auto it = e.find(key);
    if (it == e.end() || !it->is_string()) return why = std::string("no text field \"") + key + "\"", false;
    return out = it->get<std::string>(), true;
  };
  const auto count_field = [&](const char* key, auto& out) {
    using Count = std::remove_reference_t<decltype(out)>;
    const auto it = e.find(key);
    if (it == e.end() || !(std::is_unsigned_v<Count> ? it->is_number_unsigned() : it->is_number_integer()))
      return why = std::string("no ") + (std::is_unsigned_v<Count> ? "count" : "integer") + " field \"" + key + "\"",
             false;
    return out = it->get<Count>(), true;
  };
  const auto damaged = e.find("damaged");
  if (!text_field("log", r.log) || !text_field("output", output) || !text_field("status", status) ||
      !text_field("error", r.error) || !text_field("frames_xxh3", hash) || !count_field("records", r.stats.records) ||
      !count_field("rejected", r.stats.rejected) || !count_field("sensor_frames", r.stats.sensor_frames) ||
      !count_field("frames", r.stats.frames) || !count_field("failures", r.stats.failures) ||
      !count_field("frames_dropping_contacts", r.stats.frames_dropping_contacts) ||
      !count_field("contacts_dropped", r.stats.contacts_dropped) || !count_field("log_bytes", r.receipt.log_bytes) ||
      !count_field("log_mtime_ns", r.receipt.log_mtime_ns) || !count_field("frames_bytes", r.receipt.frames_bytes))
    return std::nullopt;
  if (damaged == e.end() || !damaged->is_boolean()) {
    why = "no true/false field \"damaged\"";
    return std::nullopt;
  }
  r.stats.damaged = damaged->get<bool>();
  r.interrupted = status == "interrupted";
  if (r.status() != status) {
    why = "status \"" + status + "\" is not what its counts give (\"" + r.status() + "\")";
    return std::nullopt;
  }
  if (!output.empty()) {
    char* end = nullptr;
    errno = 0;
    r.receipt.frames_xxh3 = std::strtoull(hash.c_str(), &end, 16);
    if (hash.size() != 16 || errno != 0 || end != hash.c_str() + hash.size()) {
      why = "frames_xxh3 \"" + hash + "\" is not 16 hex digits";
      return std::nullopt;
    }
    if (fs::path(output).filename() != fs::path(output) || output == "." || output == "..") {
      why = "output \"" + output + "\" is not a file name in the output folder";
      return std::nullopt;
    }
    r.output = (fs::path(out_dir) / output).string();
  }
  return r;
}

std::string journal_header(const std::string& fingerprint, LogShard shard) {
  return "{\"journal\": 1, \"fingerprint\": " + json_quoted(fingerprint) + ", \"shard\": [" +
         std::to_string(shard.index) + ", " + std::to_string(shard.count) + "]}";
}

std::optional<std::string> parse_journal_header(const std::string& line) {
  const json h = json::parse(line, nullptr, false);
  if (h.is_discarded() || !h.is_object() || !h.contains("journal") || h["journal"] != 1 || !h.contains("fingerprint") ||
      !h["fingerprint"].is_string())
    return std::nullopt;
  return h["fingerprint"].get<std::string>();
}

bool stat_log(const std::string& log, OutputReceipt& receipt) {
  struct stat st {};
  if (::stat(log.c_str(), &st) != 0) return false;
  receipt.log_bytes = static_cast<std::uint64_t>(st.st_size);
  receipt.log_mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
  return true;
}

std::optional<std::string> hash_frames(const std::string& frames, OutputReceipt& receipt) {
  const int fd = ::open(frames.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "cannot open '" + frames + "': " + std::strerror(errno);
  XXH3_state_t* state = XXH3_createState();
  (void)XXH3_64bits_reset(state);
  std::vector<char> block(1 << 20);
  std::uint64_t bytes = 0;
  std::optional<std::string> why;
  for (;;) {
    const ssize_t n = ::read(fd, block.data(), block.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      why = "cannot read '" + frames + "': " + std::strerror(errno);
      break;
    }
    if (n == 0) break;
    (void)XXH3_64bits_update(state, block.data(), static_cast<std::size_t>(n));
    bytes += static_cast<std::uint64_t>(n);
  }
  ::close(fd);
  if (!why) receipt.frames_bytes = bytes, receipt.frames_xxh3 = XXH3_64bits_digest(state);
  XXH3_freeState(state);
  return why;
}

std::optional<std::string> verify_entry(const BatchLogResult& entry) {
  if (entry.output.empty() || entry.interrupted || !entry.error.empty())
    return "it ended \"" + entry.status() + "\", without output";
  if (fs::path(entry.output).filename() != frames_file_name(entry.log))
    return "its entry names the output '" + fs::path(entry.output).filename().string() + "', not '" +
           frames_file_name(entry.log) + "'";
  OutputReceipt now;
  if (!stat_log(entry.log, now)) return std::string("the log cannot be read: ") + std::strerror(errno);
  if (now.log_bytes != entry.receipt.log_bytes || now.log_mtime_ns != entry.receipt.log_mtime_ns)
    return std::string("the log changed since (its size or modification time)");
  struct stat st {};
  if (::stat(entry.output.c_str(), &st) != 0) return "its frames file '" + entry.output + "' is gone";
  if (static_cast<std::uint64_t>(st.st_size) != entry.receipt.frames_bytes)
    return "its frames file '" + entry.output + "' has " + std::to_string(st.st_size) + " bytes, not the " +
           std::to_string(entry.receipt.frames_bytes) + " written";
  if (const auto why = hash_frames(entry.output, now)) return *why;
  if (now.frames_xxh3 != entry.receipt.frames_xxh3)
    return "its frames file '" + entry.output + "' changed since it was written (XXH3-64 " + hex64(now.frames_xxh3) +
           ", not " + hex64(entry.receipt.frames_xxh3) + ")";
  return std::nullopt;
}

}  // namespace batch

std::string settings_fingerprint(const std::string& settings) {
  return batch::hex64(XXH3_64bits(settings.data(), settings.size()));
}

std::string batch_journal_path(const std::string& summary_path) {
  fs::path p(summary_path);
  p.replace_extension(".journal");
  return p.string();
}

namespace {

/// The whole file, or nullopt when it does not exist; InputError when it exists and cannot be read.
std::optional<std::string> read_if_present(const std::string& path) {
  std::error_code error;
  if (!fs::exists(path, error)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw InputError("cannot read '" + path + "' to resume from it");
  if (!in.is_open()) throw InputError("cannot open '" + path + "' to resume from it");
  return text;
}

void take_fingerprint(BatchProgress& progress, const std::string& fingerprint, const std::string& source) {
  if (!progress.source.empty() && progress.fingerprint != fingerprint)
    throw InputError("'" + progress.source + "' and '" + source +
                     "' were written with different settings: they are not one batch");
  progress.fingerprint = fingerprint, progress.source = source;
}

}  // namespace

BatchProgress read_batch_progress(const std::string& summary_path, const std::string& journal_path) {
  BatchProgress progress;
  const std::string out_dir = fs::path(summary_path).parent_path().string();
  if (const auto text = read_if_present(summary_path)) {
    // Written whole (WholeFile) by a run that ended: a summary that does not parse was not ours.
    const json s = json::parse(*text, nullptr, false);
    if (s.is_discarded() || !s.is_object() || !s.contains("logs") || !s["logs"].is_array())
      throw InputError("'" + summary_path + "' is not a batch summary (docs/batch.md): remove it to start over");
    const auto fingerprint = s.find("fingerprint");  // absent in a summary of an older contactfuse
    take_fingerprint(progress,
                     fingerprint != s.end() && fingerprint->is_string() ? fingerprint->get<std::string>() : "",
                     summary_path);
    std::size_t n = 0;
    for (const json& e : s["logs"]) {
      ++n;
      std::string why;
      if (auto entry = batch::parse_entry(e.dump(), out_dir, why))
        progress.entries.push_back(std::move(*entry));
      else
        progress.notes.push_back(summary_path + ": entry " + std::to_string(n) + ": " + why);
    }
  }
  if (const auto text = read_if_present(journal_path)) {
    std::size_t line_number = 0, begin = 0;
    while (begin < text->size()) {
      const std::size_t newline = text->find('\n', begin);
      const bool complete = newline != std::string::npos;
      const std::string line = text->substr(begin, complete ? newline - begin : std::string::npos);
      begin = complete ? newline + 1 : text->size();
      ++line_number;
      const std::string where = journal_path + ":" + std::to_string(line_number) + ": ";
      if (line_number == 1) {
        const auto fingerprint = batch::parse_journal_header(line);
        if (!fingerprint || !complete)
          throw InputError("'" + journal_path + "' is not a batch journal (its first line): remove it to start over");
        take_fingerprint(progress, *fingerprint, journal_path);
        continue;
      }
      if (line.empty()) continue;
      std::string why;
      if (!complete) {
        progress.notes.push_back(where + "cut short (the batch was killed while writing it): its log runs again");
      } else if (auto entry = batch::parse_entry(line, out_dir, why)) {
        progress.entries.push_back(std::move(*entry));
      } else {
        progress.notes.push_back(where + why + ": its log runs again");
      }
    }
  }
  return progress;
}

}  // namespace contactfuse
