#include "fuse_stream.hpp"

#include <algorithm>
#include <cstring>
#include <istream>
#include <new>
#include <ostream>
#include <utility>
#include <vector>

#include "frame_writer.hpp"
#include "line_reader.hpp"
#include "fuse_record_parser.hpp"
#include "text_format.hpp"

namespace contactfuse {

FuseStats fuse_stream(std::istream& in, const std::string& input_name, std::ostream& out, std::ostream& err,
                      Integrator& integrator, const FuseStreamOptions& options) {
  FuseStats stats;
  std::string line, text;
  FuseRecord record;
  FuseRecordParser parser;
  std::size_t line_number = 0, length = 0;
  LineReader reader(in, options.max_record_bytes);
  while (reader.next(line, length)) {
    ++line_number;
    const bool too_long = length > options.max_record_bytes;
    if (!too_long && blank_line(line)) continue;  // blank lines are not records
    ++stats.records;
    try {
      if (too_long)
        throw InputError("record is " + std::to_string(length) + " bytes; the limit is " +
                         std::to_string(options.max_record_bytes) + " (--max-record-mib)");
      parser.parse(line, record);
      switch (record.kind) {
        case FuseRecord::Kind::kHeader:  // anywhere: these sources are active from here on
          integrator.declare_sources(record.sources);
          break;
        case FuseRecord::Kind::kDetach:
          integrator.detach(record.cloud.source, record.cloud.t_s);
          break;
        case FuseRecord::Kind::kCloud:
          if (auto frame = integrator.add_cloud(record.cloud)) {
            text.clear();
            append_frame_json(text, *frame);
            out << text << std::flush;  // streaming: a frame leaves as soon as it exists
            if (!out) {
              stats.write_failed = true;
              return stats;
            }
            ++stats.frames;
            stats.pending_clouds = 0;
          } else {
            ++stats.pending_clouds;
          }
          break;
      }
    } catch (const InputError& e) {
      ++stats.rejected;
      err << input_name << ':' << line_number << ": " << e.what() << '\n';
    } catch (const FrameError& e) {
      ++stats.failed_frames;
      err << input_name << ':' << line_number << ": " << e.what() << '\n';
    } catch (const std::bad_alloc&) {
      // The integrator gives the strong guarantee, so the state is as before this record.
      ++stats.rejected;
      err << input_name << ':' << line_number << ": out of memory reading this " << length
          << "-byte record; it changed nothing\n";
    }
  }
  return stats;
}

}  // namespace contactfuse
