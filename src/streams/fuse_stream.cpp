#include "contactfuse/streams/fuse_stream.hpp"

#include <memory>
#include <ostream>

#include "io/cfl_records.hpp"
#include "io/frame_writer.hpp"
#include "streams/log_input_impl.hpp"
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

/// Applies records in order and writes each frame as soon as it exists (streaming).
class FuseApplier {
 public:
  FuseApplier(std::ostream& out, Integrator& integrator, FuseStats& stats)
      : out_(out), integrator_(integrator), stats_(stats) {}

  /// False when the output failed.
  bool apply(FuseRecord::Kind kind, const std::vector<std::string>& sources, const HypothesisCloudView& cloud) {
    switch (kind) {
      case FuseRecord::Kind::kHeader:  // anywhere: these sources are active from here on
        integrator_.declare_sources(sources);
        break;
      case FuseRecord::Kind::kDetach: integrator_.detach(std::string(cloud.source), cloud.t_s); break;
      case FuseRecord::Kind::kCloud:
        if (auto frame = integrator_.add_cloud(cloud)) {
          text_.clear();
          append_frame_json(text_, *frame, integrator_.config().tracking.enabled);
          out_ << text_ << std::flush;
          if (!out_) return false;
          ++stats_.frames;
          stats_.pending_clouds = 0;
          stats_.frames_dropping_contacts += frame->contacts_dropped > 0 ? 1 : 0;
          stats_.contacts_dropped += frame->contacts_dropped;
        } else {
          ++stats_.pending_clouds;
        }
        break;
    }
    return true;
  }

 private:
  std::ostream& out_;
  Integrator& integrator_;
  FuseStats& stats_;
  std::string text_;
};

void take_counts(const RecordStats& read, FuseStats& stats) {
  stats.records = read.records;
  stats.rejected = read.rejected;
  stats.failed_frames = read.failed_frames;
  stats.write_failed = read.write_failed;
  stats.damaged = read.damaged;
}

}  // namespace

FuseStats fuse_stream(std::istream& in, const std::string& input_name, std::ostream& out, std::ostream& err,
                      Integrator& integrator, const FuseStreamOptions& options) {
  FuseStats stats;
  FuseApplier applier(out, integrator, stats);
  // Parsing runs ahead in parallel (the integrator's thread count); records are applied in order.
  // Other exceptions escape: the integrator promises an unchanged state only for the ones above.
  const RecordStats read = read_records_pipelined<FuseWork>(
      in, input_name, {options.max_record_bytes, OtherRecordErrors::kPropagate}, err, integrator.config().threads,
      [] { return std::make_unique<FuseWork>(); },
      [&](FuseWork& work, std::size_t) {
        const FuseRecord& r = work.record;
        return applier.apply(r.kind, r.sources, r.cloud);
      });
  take_counts(read, stats);
  return stats;
}

FuseStats fuse_log(LogInput& log, std::ostream& out, std::ostream& err, Integrator& integrator,
                   const FuseStreamOptions& options) {
  LogInput::Impl& in = log.impl();
  if (!in.bag_path.empty())
    throw InputError(in.name + " is a ROS bag: a sensor log, for generate or run (fuse reads hypothesis clouds)");
  if (!in.cfl) return fuse_stream(*in.text, in.name, out, err, integrator, options);
  cfl::Reader& reader = *in.cfl;
  const std::string& input_name = in.name;
  FuseStats stats;
  if (!reader.header_damaged() && reader.content() != cfl::Content::kClouds)
    throw InputError(input_name + ": a .cfl " + cfl::to_string(reader.content()) +
                     ", not a hypothesis-cloud log: give it to generate or run");
  FuseApplier applier(out, integrator, stats);
  FuseRecordView record;
  // No parse stage to run ahead: a stored cloud's columns are used where they lie in the chunk read.
  const RecordStats read = read_chunks(reader, input_name, {options.max_record_bytes, OtherRecordErrors::kPropagate},
                                       err, [&](const cfl::Chunk& chunk) {
                                         cfl::decode_fuse_chunk(chunk, record);
                                         return applier.apply(record.kind, record.sources, record.cloud);
                                       });
  take_counts(read, stats);
  return stats;
}

}  // namespace contactfuse
