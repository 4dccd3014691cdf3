#include "contactfuse/streams/convert_stream.hpp"

#include <cmath>
#include <memory>
#include <ostream>
#include <string>

#include "io/cfl_records.hpp"
#include "io/cfl_writer.hpp"
#include "io/frame_writer.hpp"
#include "ros/ros_bag_io.hpp"
#include "io/fuse_record_parser.hpp"
#include "io/sensor_log.hpp"
#include "streams/log_input_impl.hpp"
#include "streams/record_loop.hpp"
#include "util/text_format.hpp"

namespace contactfuse {
namespace {

/// Writes records in one format. Each call throws InputError for a record the format cannot hold.
class Sink {
 public:
  Sink(std::ostream& out, bool binary, cfl::Content content, int zstd_level, std::size_t max_record_bytes)
      : out_(out), max_record_bytes_(max_record_bytes) {
    if (binary) writer_ = std::make_unique<cfl::Writer>(out, content, cfl::WriterOptions{zstd_level});
  }
  bool fuse(const FuseRecord::Kind kind, const std::vector<std::string>& sources, const HypothesisCloudView& c) {
    if (writer_) {
      switch (kind) {
        case FuseRecord::Kind::kHeader: return writer_->sources(sources);
        case FuseRecord::Kind::kDetach: return writer_->detach(c.source, c.t_s);
        case FuseRecord::Kind::kCloud: fits(cloud_payload_bytes(c)); return writer_->cloud(c);
      }
    }
    text_.clear();
    if (kind == FuseRecord::Kind::kHeader) {
      append_sources_json(text_, sources);
    } else {
      check_finite(c);  // JSON has no NaN or infinity; a .cfl log can hold them
      if (kind == FuseRecord::Kind::kDetach)
        append_detach_json(text_, c.source, c.t_s);
      else
        append_cloud_json(text_, c);
    }
    return static_cast<bool>(out_ << text_);
  }
  bool sensor_chunk(std::span<const std::byte> payload) {
    sensor_value_tree_to_json(payload, text_);  // checked as a record either way, not copied blind
    if (writer_)
      return writer_->chunk(cfl::ChunkKind::kSensorRecord,
                            {reinterpret_cast<const char*>(payload.data()), payload.size()});
    text_ += '\n';
    return static_cast<bool>(out_ << text_);
  }
  bool sensor_line(std::string_view line) {
    sensor_record_to_value_tree(line, payload_);
    if (writer_) fits(payload_.size());
    return sensor_chunk({reinterpret_cast<const std::byte*>(payload_.data()), payload_.size()});
  }

 private:
  static void check_finite(const HypothesisCloudView& c) {
    const auto column = [](std::span<const double> v, const char* name) {
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]))
          throw InputError(std::string(name) + "[" + std::to_string(i) +
                           "] is NaN or infinite, which JSON cannot hold");
    };
    if (!std::isfinite(c.t_s)) throw InputError("t is NaN or infinite, which JSON cannot hold");
    column(c.x_m, "x"), column(c.y_m, "y"), column(c.z_m, "z"), column(c.likelihood, "likelihood");
    column(c.fx_n, "fx"), column(c.fy_n, "fy"), column(c.fz_n, "fz");
  }

  /// A record the reader would reject for its size is refused here, where the input's place is known.
  void fits(std::size_t bytes) const {
    if (bytes > max_record_bytes_)
      throw InputError("the record is " + std::to_string(bytes) + " bytes as .cfl, beyond the limit of " +
                       std::to_string(max_record_bytes_) + " a reader applies (--max-record-mib)");
  }
  static std::size_t cloud_payload_bytes(const HypothesisCloudView& c) {
    return sizeof(cfl::CloudFixed) + cfl::padded(c.source.size()) + (c.has_force() ? 7 : 4) * c.size() * sizeof(double);
  }

  std::ostream& out_;
  std::size_t max_record_bytes_;
  std::unique_ptr<cfl::Writer> writer_;
  std::string text_, payload_;
};

}  // namespace

ConvertStats convert_log(LogInput& log, std::ostream& out, std::ostream& err, const ConvertOptions& options) {
  if (options.zstd_level < 0 || options.zstd_level > 19)
    throw InputError("zstd level " + std::to_string(options.zstd_level) + " is outside [0, 19]");
  LogInput::Impl& in = log.impl();
  ConvertStats stats;
  stats.content = options.content;
  if (in.cfl && !in.cfl->header_damaged()) stats.content = log.cfl_content();
  const bool binary = options.output_format == LogFormat::kCfl;
  // Made at the first record whose kind is known (a .cfl file header says what its records are).
  std::unique_ptr<Sink> sink;
  const auto sink_for = [&](LogContent content) -> Sink& {
    if (!sink) {
      stats.content = content;
      sink = std::make_unique<Sink>(out, binary,
                                    content == LogContent::kClouds ? cfl::Content::kClouds : cfl::Content::kSensors,
                                    options.zstd_level, in.max_record_bytes);
    }
    return *sink;
  };
  if (stats.content) sink_for(*stats.content);
  const RecordLoopOptions loop{in.max_record_bytes, OtherRecordErrors::kPropagate};
  RecordStats read;
  if (!in.bag_path.empty()) {
    if (!options.bag_topics)
      throw InputError(
          in.name +
          " is a ROS bag: it needs a topic map saying which topic feeds which sensor (--topics FILE; docs/ros.md)");
    if (options.content == LogContent::kClouds)
      throw InputError(in.name + " is a ROS bag: it converts to a sensor log, not a hypothesis-cloud log");
    Sink& to = sink_for(LogContent::kSensors);
    std::string line;
    read = read_bag(in.bag_path, *options.bag_topics, in.name, loop, err, [&](rosbag_io::Message& m) {
      if (m.kind != rosbag_io::Message::Kind::kPoints) return to.sensor_line(m.record);
      line = "{\"t\":";
      append_log_number(line, m.t_s);
      line += m.camera_frame ? ",\"type\":\"points\",\"frame\":\"camera\",\"points\":["
                             : ",\"type\":\"points\",\"frame\":\"root\",\"points\":[";
      for (std::size_t i = 0; i < m.x.size(); ++i) {
        if (i) line += ',';
        line += '[';
        append_log_number(line, m.x[i]), line += ',', append_log_number(line, m.y[i]), line += ',',
            append_log_number(line, m.z[i]);
        line += ']';
      }
      line += "]}";
      // The record limit is on the text a JSON Lines reader would meet (a float32 coordinate takes
      // up to 17 digits): a record over it is left out here, not written for every reader to refuse.
      if (!binary && line.size() > loop.max_record_bytes)
        throw InputError("as JSON Lines this cloud of " + std::to_string(m.x.size()) + " points is " +
                         std::to_string(line.size()) + " bytes, over the record limit of " +
                         std::to_string(loop.max_record_bytes) +
                         " (--max-record-mib); convert to .cfl, which holds it");
      if (m.dropped_points)
        err << in.name << ": message " << m.number << " on " << m.topic << ": " << m.dropped_points
            << " points without depth (NaN) left out of the cloud\n";
      return to.sensor_line(line);
    });
  } else if (in.cfl) {
    FuseRecordView record;
    read = read_chunks(*in.cfl, in.name, loop, err, [&](const cfl::Chunk& chunk) {
      if (*stats.content == LogContent::kSensors) {
        if (chunk.kind != cfl::ChunkKind::kSensorRecord)
          throw InputError("chunk kind " + std::to_string(static_cast<std::uint32_t>(chunk.kind)) +
                           " is not a sensor record (16)");
        return sink->sensor_chunk(chunk.payload);
      }
      cfl::decode_fuse_chunk(chunk, record);
      return sink->fuse(record.kind, record.sources, record.cloud);
    });
  } else {
    FuseRecordParser parser;
    FuseRecord record;
    read = read_records(*in.text, in.name, loop, err, [&](std::string_view line, std::size_t) {
      if (!stats.content) {
        switch (guess_record_family(line)) {
          case RecordFamily::kFuse: sink_for(LogContent::kClouds); break;
          case RecordFamily::kSensor: sink_for(LogContent::kSensors); break;
          case RecordFamily::kUnknown:
            throw InputError(
                "neither a hypothesis-cloud record (\"source\" or \"sources\") nor a sensor record "
                "(\"type\"), so the log's kind is still unknown (convert --kind says it)");
        }
      }
      if (*stats.content == LogContent::kSensors) return sink->sensor_line(line);
      parser.parse(line, record);
      return sink->fuse(record.kind, record.sources, record.cloud);
    });
  }
  if (!sink && binary) sink_for(LogContent::kClouds);  // no record told: an empty log of either kind
  out.flush();
  stats.records = read.records;
  stats.rejected = read.rejected;
  stats.damaged = read.damaged;
  stats.write_failed = read.write_failed || !out;
  return stats;
}

}  // namespace contactfuse
