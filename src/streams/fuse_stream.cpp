#include "contactfuse/streams/fuse_stream.hpp"

#include <memory>
#include <ostream>

#include "io/frame_writer.hpp"
#include "io/fuse_record_parser.hpp"
#include "streams/record_loop.hpp"

namespace contactfuse {

namespace {

/// One record in flight: its parser (simdjson keeps buffers) and what it parsed.
struct FuseWork {
  FuseRecordParser parser;
  FuseRecord record;
  void parse(std::string_view line) { parser.parse(line, record); }
};

}  // namespace

FuseStats fuse_stream(std::istream& in, const std::string& input_name, std::ostream& out, std::ostream& err,
                      Integrator& integrator, const FuseStreamOptions& options) {
  FuseStats stats;
  std::string text;
  // Parsing runs ahead in parallel (the integrator's thread count); records are applied in order.
  // Other exceptions escape: the integrator promises an unchanged state only for the ones above.
  const RecordStats read = read_records_pipelined<FuseWork>(
      in, input_name, {options.max_record_bytes, OtherRecordErrors::kPropagate}, err, integrator.config().threads,
      [] { return std::make_unique<FuseWork>(); },
      [&](FuseWork& work, std::size_t) {
        const FuseRecord& record = work.record;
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
              append_frame_json(text, *frame, integrator.config().tracking.enabled);
              out << text << std::flush;  // streaming: a frame leaves as soon as it exists
              if (!out) return false;
              ++stats.frames;
              stats.pending_clouds = 0;
            } else {
              ++stats.pending_clouds;
            }
            break;
        }
        return true;
      });
  stats.records = read.records;
  stats.rejected = read.rejected;
  stats.failed_frames = read.failed_frames;
  stats.write_failed = read.write_failed;
  return stats;
}

}  // namespace contactfuse
