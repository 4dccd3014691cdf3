#include "streams/record_loop.hpp"

#include <exception>
#include <limits>
#include <new>
#include <ostream>

#include "contactfuse/core/types.hpp"
#include "io/cfl_reader.hpp"
#include "io/line_reader.hpp"

namespace contactfuse {

std::ostream& operator<<(std::ostream& out, const RecordPlace& place) {
  if (place.topic) return out << place.input << ": message " << place.number << " on " << *place.topic;
  if (place.chunk) return out << place.input << ": chunk " << place.number << " (byte " << place.offset << ')';
  return out << place.input << ':' << place.number;
}

bool process_record(const std::string& input_name, std::size_t line_number, std::size_t length,
                    const RecordLoopOptions& options, std::ostream& err, RecordStats& stats,
                    const std::function<bool()>& body) {
  return process_record(RecordPlace{input_name, line_number, 0, false}, length, options, err, stats, body);
}

bool process_record(const RecordPlace& place, std::size_t length, const RecordLoopOptions& options, std::ostream& err,
                    RecordStats& stats, const std::function<bool()>& body) {
  ++stats.records;
  const auto report = [&](const char* reason) { err << place << ": " << reason << '\n'; };
  try {
    if (length > options.max_record_bytes)  // LineReader kept only its first bytes: it is never parsed
      throw InputError("record is " + std::to_string(length) + " bytes; the limit is " +
                       std::to_string(options.max_record_bytes) + " (--max-record-mib)");
    if (!body()) {
      stats.write_failed = true;
      return false;
    }
  } catch (const InputError& e) {
    ++stats.rejected;
    report(e.what());
  } catch (const FrameError& e) {
    ++stats.failed_frames;
    report(e.what());
  } catch (const std::bad_alloc&) {
    // Reported as changing nothing: the integrator gives the strong guarantee (fuse), and the
    // sensor-log parser writes only its output record (generate).
    ++stats.rejected;
    err << place << ": out of memory reading this " << length << "-byte record; it changed nothing\n";
  } catch (const std::exception& e) {
    if (options.other_errors == OtherRecordErrors::kPropagate) throw;
    ++stats.rejected;
    report(e.what());
  }
  return true;
}

bool read_serially(LineReader& reader, std::size_t& line_number, const std::string& input_name,
                   const RecordLoopOptions& options, std::ostream& err, RecordStats& stats, const RecordHandler& handle,
                   std::size_t max_records) {
  std::string line;
  std::size_t length = 0, taken = 0;
  while (taken < max_records && reader.next(line, length)) {
    ++line_number;
    if (length <= options.max_record_bytes && blank_line(line)) continue;  // blank lines are not records
    ++taken;
    if (!process_record(input_name, line_number, length, options, err, stats,
                        [&] { return handle(line, line_number); }))
      return false;
  }
  return taken == max_records;
}

RecordStats read_records(std::istream& in, const std::string& input_name, const RecordLoopOptions& options,
                         std::ostream& err, const RecordHandler& handle) {
  RecordStats stats;
  std::size_t line_number = 0;
  LineReader reader(in, options.max_record_bytes);
  read_serially(reader, line_number, input_name, options, err, stats, handle, std::numeric_limits<std::size_t>::max());
  return stats;
}

RecordStats read_chunks(cfl::Reader& reader, const std::string& input_name, const RecordLoopOptions& options,
                        std::ostream& err, const ChunkHandler& handle) {
  RecordStats stats;
  cfl::Chunk chunk;
  while (reader.next(chunk)) {
    const RecordPlace place{input_name, chunk.number, chunk.offset, true};
    // A chunk over the limit comes without its payload: process_record rejects it by its size.
    if (!process_record(place, chunk.raw_bytes, options, err, stats, [&] { return handle(chunk); })) return stats;
  }
  if (reader.damage()) {
    stats.damaged = true;
    err << input_name << ": " << *reader.damage() << '\n';
  }
  return stats;
}

}  // namespace contactfuse
