#include "fuse_stream.hpp"

#include <istream>
#include <ostream>

#include "frame_writer.hpp"
#include "fuse_log.hpp"

namespace contactfuse {

FuseStats fuse_stream(std::istream& in, const std::string& input_name, std::ostream& out, std::ostream& err,
                      Integrator& integrator) {
  FuseStats stats;
  std::string line, text;
  FuseRecord record;
  std::size_t line_number = 0;
  bool seen_record = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;  // blank lines are not records
    ++stats.records;
    try {
      parse_fuse_record(line, record);
      switch (record.kind) {
        case FuseRecord::Kind::kHeader:
          if (seen_record) throw InputError("a sources header must be the first record");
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
            ++stats.frames;
            stats.pending_clouds = 0;
          } else {
            ++stats.pending_clouds;
          }
          break;
      }
      seen_record = true;
    } catch (const InputError& e) {
      ++stats.rejected;
      err << input_name << ':' << line_number << ": " << e.what() << '\n';
    }
  }
  return stats;
}

}  // namespace contactfuse
