#include "fuse_stream.hpp"

#include <istream>
#include <new>
#include <ostream>
#include <utility>

#include "frame_writer.hpp"
#include "fuse_log.hpp"
#include "text_format.hpp"

namespace contactfuse {
namespace {

/// std::getline with a bound: a line longer than `limit` bytes is consumed up to its newline but not
/// kept (its first bytes are), so a huge or unterminated record cannot exhaust memory. Returns false at
/// end of input with nothing read; `too_long` tells whether the line was cut.
bool read_line(std::istream& in, std::string& line, std::size_t limit, bool& too_long, std::size_t& length) {
  line.clear();
  too_long = false;
  length = 0;
  std::streambuf* buf = in.rdbuf();
  bool any = false;
  for (;;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return any;
    }
    any = true;
    if (c == '\n') return true;
    ++length;
    if (line.size() < limit) {
      line.push_back(static_cast<char>(c));
    } else {
      too_long = true;
    }
  }
}

bool blank(const std::string& line) { return line.find_first_not_of(" \t\r") == std::string::npos; }

}  // namespace

FuseStats fuse_stream(std::istream& in, const std::string& input_name, std::ostream& out, std::ostream& err,
                      Integrator& integrator, const FuseStreamOptions& options) {
  FuseStats stats;
  std::string line, text;
  FuseRecord record;
  std::size_t line_number = 0, length = 0;
  bool too_long = false, first = true;
  while (read_line(in, line, options.max_record_bytes, too_long, length)) {
    ++line_number;
    if (!too_long && blank(line)) continue;  // blank lines are not records
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++stats.records;
    const bool is_first = std::exchange(first, false);
    try {
      if (too_long)
        throw InputError("record is " + std::to_string(length) + " bytes; the limit is " +
                         std::to_string(options.max_record_bytes) + " (--max-record-mib)");
      parse_fuse_record(line, record);
      switch (record.kind) {
        case FuseRecord::Kind::kHeader:
          if (!is_first) throw InputError("a sources header must be the first record");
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
    } catch (const std::bad_alloc&) {
      // The integrator gives the strong guarantee, so the state is as before this record.
      ++stats.rejected;
      err << input_name << ':' << line_number << ": out of memory processing this " << length << "-byte record\n";
    }
  }
  return stats;
}

}  // namespace contactfuse
