// The record loop over a ROS bag (streams/record_loop.hpp), in a file of its own: only the verbs
// that read sensor logs (generate, run, convert) use it, so whoever only fuses links no ROS.
#include <ostream>

#include "ros/ros_bag_io.hpp"
#include "streams/record_loop.hpp"

namespace contactfuse {

RecordStats read_bag(const std::string& path, const BagTopicMap& topics, const std::string& input_name,
                     const RecordLoopOptions& options, std::ostream& err, const BagHandler& handle) {
  rosbag_io::SensorReader reader(path, topics);  // throws InputError: the bag cannot be used at all
  for (const std::string& note : reader.notes()) err << input_name << ": warning: " << note << '\n';
  RecordStats stats;
  stats.records = stats.rejected = reader.rosbag_refusals();  // messages rosbag would not load: lost records
  rosbag_io::Message message;
  while (reader.next(message)) {
    const RecordPlace place{input_name, message.number, 0, false, &message.topic};
    // A cloud's limit is on the JSON text it would be (about 24 bytes a point), as in a sensor log.
    const std::size_t length =
        message.kind == rosbag_io::Message::Kind::kPoints ? 24 * message.x.size() : message.record.size();
    if (!process_record(place, length, options, err, stats, [&] {
          if (message.kind == rosbag_io::Message::Kind::kRejected) throw InputError(message.error);
          return handle(message);
        }))
      return stats;
  }
  for (const std::string& note : reader.late_notes()) err << input_name << ": warning: " << note << '\n';
  if (reader.late_uncounted())
    err << input_name << ": warning: rosbag: " << reader.late_uncounted() << " more messages while reading\n";
  if (!reader.damage().empty()) {
    stats.damaged = true;
    err << input_name << ": the bag is damaged, " << reader.damage() << "; the rest was not read\n";
  }
  return stats;
}

}  // namespace contactfuse
