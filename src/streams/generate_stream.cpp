#include "contactfuse/streams/generate_stream.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <utility>

#include "io/cfl_writer.hpp"
#include "io/frame_writer.hpp"
#include "ros/ros_bag_io.hpp"
#include "streams/frame_fusion.hpp"
#include "streams/log_input_impl.hpp"
#include "streams/record_loop.hpp"
#include "io/sensor_log.hpp"
#include "util/text_format.hpp"

namespace contactfuse {
namespace {

class Job {
 public:
  Job(const std::string& name, std::ostream& out, std::ostream& err, GeneratorSet& generators, Integrator* integrator,
      GenerateStats& stats, const GenerateStreamOptions& options)
      : name_(name), out_(out), err_(err), generators_(generators), integrator_(integrator), stats_(stats),
        book_(options.detach_after_s), on_frame_(options.on_frame) {
    if (integrator_) fusion_.emplace(generators_, *integrator_, options.detach_after_s);
    if (!integrator_ && options.output_format == LogFormat::kCfl)
      binary_.emplace(out_, cfl::Content::kClouds, cfl::WriterOptions{options.zstd_level});
  }

  /// A ROS bag's records are its messages: places read "INPUT: message N", not "INPUT:N".
  void number_messages() { messages_ = true; }

  /// Adds one parsed record to the open frame, closing that frame first when the record is later.
  void add(SensorRecord& r, std::size_t line) {  // takes the record's arrays
    if (!std::isfinite(r.t_s)) throw InputError("t must be finite");
    if (r.t_s < newest_)
      throw InputError("time goes backwards: t = " + format_number(r.t_s) + " s is before the newest time read, " +
                       format_number(newest_) + " s");
    if (open_ && r.t_s > frame_.t_s) flush();
    if (stats_.write_failed) return;
    using Kind = SensorRecord::Kind;
    if (r.kind == Kind::kScene) {  // the generators' state, not a sensor reading: it opens no frame
      generators_.set_scene(r.scene);
      newest_ = r.t_s;
      return;
    }
    const auto once = [&](bool taken) {
      if (taken)
        throw InputError(std::string("a second ") + to_string(r.kind) + " record at t = " + format_number(r.t_s) +
                         " s: one a time (the first is kept)");
    };
    switch (r.kind) {
      case Kind::kJoints:
        for (const auto& [joint, value] : r.joints) frame_.joints[joint] = value;
        frame_.joints_updated = true;
        frame_.joints_t_s = r.t_s;
        break;
      case Kind::kHand:
        if (r.commanded) frame_.hand_commanded = *r.commanded;
        if (r.actuated) frame_.hand_actuated = *r.actuated;
        break;
      case Kind::kWrench:
        once(frame_.wrench.has_value());
        frame_.wrench = r.wrench;
        break;
      case Kind::kTactile:
        once(std::any_of(frame_.tactile.begin(), frame_.tactile.end(),
                         [&](const TactileReading& t) { return t.pad == r.tactile.pad; }));
        frame_.tactile.push_back(std::move(r.tactile));
        break;
      case Kind::kPoints:
        once(frame_.points.has_value());
        stats_.dropped_points += r.dropped_points;
        frame_.points = std::move(r.points);
        frame_.points_in_camera_frame = r.points_in_camera_frame;
        break;
      case Kind::kObjectPose:
        once(frame_.object.has_value());
        frame_.object = std::move(r.object);
        break;
      case Kind::kScene: break;  // applied above
    }
    if (!open_) first_line_ = line;
    if (!lines_.count(r.kind)) lines_[r.kind] = line;
    open_ = true;
    frame_.t_s = newest_ = r.t_s;
  }

  /// Runs the generators on the open frame and writes what they give. Never throws: what goes wrong
  /// is reported and counted, and the next frame starts clean either way.
  void flush() {
    if (!open_) return;
    open_ = false;
    ++stats_.sensor_frames;
    // Take this frame's inputs out first; the robot's state (joints, hand flags) carries over.
    SensorFrame frame;
    frame.t_s = frame_.t_s;
    frame.joints = frame_.joints;
    frame.joints_updated = std::exchange(frame_.joints_updated, false);
    frame.joints_t_s = frame_.joints_t_s;
    frame.hand_commanded = frame_.hand_commanded, frame.hand_actuated = frame_.hand_actuated;
    frame.wrench = std::exchange(frame_.wrench, std::nullopt);
    frame.tactile = std::exchange(frame_.tactile, {});
    frame.points = std::exchange(frame_.points, std::nullopt);
    frame.points_in_camera_frame = frame_.points_in_camera_frame;
    frame.object = std::exchange(frame_.object, std::nullopt);
    const std::map<SensorRecord::Kind, std::size_t> lines = std::exchange(lines_, {});
    try {
      emit(frame, lines);
    } catch (const std::exception& e) {  // bad_alloc, or an integrator refusing a declaration
      ++stats_.failures;
      err_ << at(first_line_) << ": the sensor frame at t = " << format_number(frame.t_s)
           << " s was not completed: " << e.what() << '\n';
    }
  }

 private:
  void emit(const SensorFrame& frame, const std::map<SensorRecord::Kind, std::size_t>& lines) {
    const GeneratedClouds generated = generators_.generate(frame);
    for (const std::string& w : generated.warnings)
      err_ << at(line_for(lines, "joints", first_line_)) << ": warning: " << w << '\n';
    for (const GeneratorFailure& f : generated.failures) {
      ++stats_.failures;
      err_ << at(line_for(lines, f.generator, first_line_)) << ": " << f.generator << " generator: " << f.message
           << '\n';
    }
    if (fusion_) {
      fusion_->apply_source_changes(generated.clouds, frame.t_s);
    } else if (!write_source_changes(generated.clouds, frame.t_s)) {
      return;
    }
    for (const HypothesisCloud& cloud : generated.clouds) {
      ++stats_.clouds;
      text_.clear();
      std::optional<Frame> written_frame;  // run: handed to on_frame once written
      if (binary_) {
        if (!written(binary_->cloud(cloud))) return;
      } else if (!fusion_) {
        append_cloud_json(text_, cloud);
      } else {
        try {
          if (auto fused = fusion_->fuse(cloud)) {
            append_frame_json(text_, *fused, integrator_->config().tracking.enabled);
            if (on_frame_) written_frame = std::move(*fused);
            ++stats_.frames;
            stats_.pending_clouds = 0;
            stats_.frames_dropping_contacts += fused->contacts_dropped > 0 ? 1 : 0;
            stats_.contacts_dropped += fused->contacts_dropped;
          } else {
            ++stats_.pending_clouds;
          }
        } catch (const std::exception& e) {  // InputError (a point off the grid), FrameError, bad_alloc
          ++stats_.failures;
          err_ << at(first_line_) << ": fusing the " << json_quoted(cloud.source)
               << " cloud at t = " << format_number(cloud.t_s) << " s: " << e.what() << '\n';
        }
      }
      if (!text_.empty() && !write(text_)) return;  // streaming: each result leaves as soon as it exists
      if (written_frame) {
        try {
          on_frame_(*written_frame, *integrator_);
        } catch (const std::exception& e) {
          err_ << name_ << ": the frame at t = " << format_number(written_frame->t_s) << " s: " << e.what() << '\n';
          stats_.write_failed = stats_.sink_failed = true;
          return;
        }
      }
    }
  }

  /// generate: the frame's source changes as records (SourceBook), before its clouds. False when the
  /// output failed.
  bool write_source_changes(const std::vector<HypothesisCloud>& clouds, double t_s) {
    for (const std::string& source : book_.silent(clouds, t_s)) {
      if (binary_) {
        if (!written(binary_->detach(source, t_s))) return false;
      } else {
        text_.clear();
        append_detach_json(text_, source, t_s);
        if (!write(text_)) return false;
      }
      book_.forget(source);
    }
    const std::vector<std::string> fresh = book_.deliver(clouds);
    if (fresh.empty()) return true;
    if (binary_) {
      if (!written(binary_->sources(fresh))) return false;
    } else {
      text_.clear();
      append_sources_json(text_, fresh);
      if (!write(text_)) return false;
    }
    book_.declare(fresh);
    return true;
  }

  struct Place {
    const std::string& name;
    std::size_t number;
    bool message;
    friend std::ostream& operator<<(std::ostream& o, const Place& p) {
      return p.message ? o << p.name << ": message " << p.number : o << p.name << ':' << p.number;
    }
  };
  Place at(std::size_t number) const { return {name_, number, messages_}; }

  bool written(bool ok) {
    if (ok) out_.flush();  // streaming, as for text
    if (!ok || !out_) stats_.write_failed = true;
    return !stats_.write_failed;
  }

  bool write(const std::string& text) {
    out_ << text << std::flush;
    if (!out_) stats_.write_failed = true;
    return !stats_.write_failed;
  }

  /// The line of the record that fed a generator, for its messages.
  static std::size_t line_for(const std::map<SensorRecord::Kind, std::size_t>& lines, const std::string& generator,
                              std::size_t fallback) {
    using Kind = SensorRecord::Kind;
    static const std::map<std::string, Kind> inputs = {{"tactile", Kind::kTactile},     {"force_torque", Kind::kWrench},
                                                       {"range", Kind::kPoints},        {"finger_pose", Kind::kJoints},
                                                       {"motion", Kind::kJoints},       {"joints", Kind::kJoints},
                                                       {"simulator", Kind::kObjectPose}};
    const auto input = inputs.find(generator);
    if (input == inputs.end()) return fallback;
    const auto it = lines.find(input->second);
    return it == lines.end() ? fallback : it->second;
  }

  const std::string& name_;
  std::ostream& out_;
  std::ostream& err_;
  GeneratorSet& generators_;
  Integrator* integrator_;
  GenerateStats& stats_;
  SensorFrame frame_;
  bool open_ = false;
  double newest_ = -std::numeric_limits<double>::infinity();
  std::size_t first_line_ = 0;
  bool messages_ = false;
  std::map<SensorRecord::Kind, std::size_t> lines_;
  std::string text_;
  SourceBook book_;  // generate: the sources, written as records
  std::optional<FrameFusion> fusion_;  // run: the generators into the integrator
  const std::function<void(const Frame&, const Integrator&)>& on_frame_;
  std::optional<cfl::Writer> binary_;  // generate with LogFormat::kCfl
};

}  // namespace

GenerateStats generate_stream(std::istream& in, const std::string& input_name, std::ostream& out, std::ostream& err,
                              const SensorModel& sensors, GeneratorSet& generators, Integrator* integrator,
                              const GenerateStreamOptions& options) {
  GenerateStats stats;
  Job job(input_name, out, err, generators, integrator, stats, options);
  // Other exceptions reject the record: parsing may read a pcd file (a file system error there is
  // that record's problem), and it changes nothing before the record is complete. The job catches
  // its own failures (generators, fusing, FrameError included), so read.failed_frames stays 0.
  // Parsing runs ahead in parallel (the generators' thread count); records reach the job in order.
  struct SensorWork {
    const SensorModel& sensors;
    const std::string& base_dir;
    SensorRecord record;
    void parse(std::string_view line) { parse_sensor_record(line, sensors, base_dir, record); }
  };
  const RecordStats read = read_records_pipelined<SensorWork>(
      in, input_name, {options.max_record_bytes, OtherRecordErrors::kReject}, err, generators.config().threads,
      [&] {
        return std::make_unique<SensorWork>(SensorWork{sensors, options.base_dir, {}});
      },
      [&](SensorWork& work, std::size_t line_number) {
        if (options.stop && options.stop->load()) return !(stats.interrupted = true);
        job.add(work.record, line_number);
        return !stats.write_failed;  // the job writes when a later record closes a frame
      });
  stats.records = read.records;
  stats.rejected = read.rejected;
  if (!stats.write_failed && !stats.interrupted) job.flush();  // reports its own failures
  return stats;
}

namespace {

/// generate_log on a ROS bag: its mapped messages are the records, numbered in bag-time order.
GenerateStats generate_bag(LogInput::Impl& in, std::ostream& out, std::ostream& err, const SensorModel& sensors,
                           GeneratorSet& generators, Integrator* integrator, const GenerateStreamOptions& options) {
  if (!options.bag_topics)
    throw InputError(
        in.name +
        " is a ROS bag: it needs a topic map saying which topic feeds which sensor (--topics FILE; docs/ros.md)");
  GenerateStats stats;
  Job job(in.name, out, err, generators, integrator, stats, options);
  job.number_messages();
  SensorRecord record;
  const RecordStats read =
      read_bag(in.bag_path, *options.bag_topics, in.name, {options.max_record_bytes, OtherRecordErrors::kReject}, err,
               [&](rosbag_io::Message& m) {
                 if (options.stop && options.stop->load()) return !(stats.interrupted = true);
                 if (m.kind == rosbag_io::Message::Kind::kPoints) {
                   record = SensorRecord{};
                   record.kind = SensorRecord::Kind::kPoints;
                   record.t_s = m.t_s;
                   record.points.x = std::move(m.x), record.points.y = std::move(m.y), record.points.z = std::move(m.z);
                   record.points_in_camera_frame = m.camera_frame;
                   record.dropped_points = m.dropped_points;
                 } else {
                   parse_sensor_record(m.record, sensors, options.base_dir, record);
                 }
                 try {
                   job.add(record, m.number);
                 } catch (const InputError& e) {
                   if (std::string_view(e.what()).rfind("time goes backwards", 0) != 0) throw;
                   throw InputError(std::string(e.what()) +
                                    " (more than reorder_s late in stamp order; "
                                    "when one topic's stamps run on another clock, stamps: bag in the "
                                    "topic map orders by the bag's receipt times)");
                 }
                 return !stats.write_failed;
               });
  stats.records = read.records;
  stats.rejected = read.rejected;
  stats.damaged = read.damaged;
  if (!stats.write_failed && !stats.interrupted) job.flush();
  return stats;
}

}  // namespace

GenerateStats generate_log(LogInput& log, std::ostream& out, std::ostream& err, const SensorModel& sensors,
                           GeneratorSet& generators, Integrator* integrator, const GenerateStreamOptions& options) {
  LogInput::Impl& in = log.impl();
  if (!in.bag_path.empty()) return generate_bag(in, out, err, sensors, generators, integrator, options);
  if (!in.cfl) return generate_stream(*in.text, in.name, out, err, sensors, generators, integrator, options);
  cfl::Reader& reader = *in.cfl;
  const std::string& input_name = in.name;
  if (!reader.header_damaged() && reader.content() != cfl::Content::kSensors)
    throw InputError(input_name + ": a .cfl " + cfl::to_string(reader.content()) +
                     ", not a sensor log: give it to fuse");
  GenerateStats stats;
  Job job(input_name, out, err, generators, integrator, stats, options);
  SensorRecord record;
  const RecordStats read = read_chunks(
      reader, input_name, {options.max_record_bytes, OtherRecordErrors::kReject}, err, [&](const cfl::Chunk& chunk) {
        if (options.stop && options.stop->load()) return !(stats.interrupted = true);
        if (chunk.kind != cfl::ChunkKind::kSensorRecord)
          throw InputError("chunk kind " + std::to_string(static_cast<std::uint32_t>(chunk.kind)) +
                           " is not a sensor record (16)");
        parse_sensor_chunk(chunk.payload, sensors, options.base_dir, record);
        job.add(record, chunk.number);
        return !stats.write_failed;
      });
  stats.records = read.records;
  stats.rejected = read.rejected;
  stats.damaged = read.damaged;
  if (!stats.write_failed && !stats.interrupted) job.flush();
  return stats;
}

}  // namespace contactfuse
