// ROS 1 bags (src/ros/ros_bag_io.hpp). Compiled as C++17: the generated ROS message headers use
// std::allocator<void>::rebind, which C++20 removed.
#include "ros/ros_bag_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <deque>
#include <queue>
#include <unordered_set>
#include <set>
#include <utility>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float32MultiArray.h>
#include <visualization_msgs/MarkerArray.h>

#include "contactfuse/core/errors.hpp"
#include "ros/ros_bag_check.hpp"
#include "util/console_capture.hpp"
#include "util/text_format.hpp"

namespace contactfuse {

bool ros_bags_supported() { return true; }

namespace rosbag_io {
namespace {

/// The reorder buffer's bound in bytes (records and points), whatever reorder_s holds.
constexpr std::size_t kMaxPendingBytes = std::size_t{1} << 30;
/// rosbag's words while reading kept for the end (one line each); beyond these, counted.
constexpr std::size_t kMaxLateNotes = 100;

/// What each mapped topic becomes.
enum class Role { kJoints, kWrench, kPoints, kTactile, kObjectPose, kCommanded, kActuated };

struct Route {
  Role role;
  std::string expected_type;  ///< the ROS message type its sensor reads
  const BagTopicMap::Tactile* tactile = nullptr;
};

std::string md5_of(Role role) {
  namespace mt = ros::message_traits;
  switch (role) {
    case Role::kJoints: return mt::MD5Sum<sensor_msgs::JointState>::value();
    case Role::kWrench: return mt::MD5Sum<geometry_msgs::WrenchStamped>::value();
    case Role::kPoints: return mt::MD5Sum<sensor_msgs::PointCloud2>::value();
    case Role::kTactile: return mt::MD5Sum<std_msgs::Float32MultiArray>::value();
    case Role::kObjectPose: return mt::MD5Sum<geometry_msgs::PoseStamped>::value();
    case Role::kCommanded:
    case Role::kActuated: return mt::MD5Sum<std_msgs::Bool>::value();
  }
  return "";
}

/// A message of type T from its bytes, each length checked first (check_message_lengths): rosbag's
/// own instantiate() would allocate whatever a corrupt length prefix claims.
template <class T>
T read_message(const rosbag::MessageInstance& m, WireType type, std::vector<std::uint8_t>& bytes) {
  const std::uint32_t n = m.size();
  bytes.resize(n);
  ros::serialization::OStream out(bytes.data(), n);
  m.write(out);
  check_message_lengths(bytes.data(), n, type);
  T message;
  ros::serialization::IStream in(bytes.data(), n);
  ros::serialization::deserialize(in, message);
  return message;
}

/// A message's t: its header stamp (sec + nsec / 1e9), or the bag's receipt time when the map says
/// so, the type has no header, or the stamp is zero (ROS's "not set").
double stamp_s(const ros::Time& stamp, const ros::Time& received, bool header_stamps) {
  const ros::Time& t = header_stamps && !stamp.isZero() ? stamp : received;
  return static_cast<double>(t.sec) + static_cast<double>(t.nsec) / 1e9;
}

void begin_record(std::string& out, double t, const char* type) {
  out = "{\"t\":";
  append_log_number(out, t);
  out += ",\"type\":\"";
  out += type;
  out += '"';
}

void append_finite(std::string& out, double v, const std::string& what) {
  if (!std::isfinite(v)) throw InputError(what + " is not finite");
  append_log_number(out, v);
}

void joints_record(const sensor_msgs::JointState& m, double t, std::string& out) {
  if (m.name.size() != m.position.size())
    throw InputError("JointState has " + std::to_string(m.name.size()) + " names and " +
                     std::to_string(m.position.size()) + " positions");
  begin_record(out, t, "joints");
  out += ",\"positions\":{";
  std::set<std::string> seen;
  for (std::size_t i = 0; i < m.name.size(); ++i) {
    if (!seen.insert(m.name[i]).second) throw InputError("JointState names joint " + json_quoted(m.name[i]) + " twice");
    if (i) out += ',';
    append_json_string(out, m.name[i]);
    out += ':';
    append_finite(out, m.position[i], "the position of joint " + json_quoted(m.name[i]));
  }
  out += "}}";
}

void wrench_record(const geometry_msgs::WrenchStamped& m, double t, std::string& out) {
  begin_record(out, t, "wrench");
  out += ",\"wrench\":[";
  const double v[6] = {m.wrench.force.x,  m.wrench.force.y,  m.wrench.force.z,
                       m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z};
  static const char* const names[6] = {"force.x", "force.y", "force.z", "torque.x", "torque.y", "torque.z"};
  for (int i = 0; i < 6; ++i) {
    if (i) out += ',';
    append_finite(out, v[i], std::string("wrench.") + names[i]);
  }
  out += "]}";
}

void tactile_record(const std_msgs::Float32MultiArray& m, const BagTopicMap::Tactile& pad, double t, std::string& out) {
  std::size_t rows = static_cast<std::size_t>(pad.rows), cols = static_cast<std::size_t>(pad.cols);
  const auto& dims = m.layout.dim;
  if (!dims.empty()) {
    if (dims.size() != 2)
      throw InputError("Float32MultiArray layout has " + std::to_string(dims.size()) +
                       " dimensions; a pad has 2 (rows, cols)");
    if (rows && (dims[0].size != rows || dims[1].size != cols))
      throw InputError("Float32MultiArray layout is " + std::to_string(dims[0].size) + " x " +
                       std::to_string(dims[1].size) + "; topics.yml gives " + std::to_string(rows) + " x " +
                       std::to_string(cols));
    rows = dims[0].size, cols = dims[1].size;
    if (dims[1].stride != cols || dims[0].stride != rows * cols)
      throw InputError("Float32MultiArray layout strides are " + std::to_string(dims[0].stride) + ", " +
                       std::to_string(dims[1].stride) + "; only dense row-major (" + std::to_string(rows * cols) +
                       ", " + std::to_string(cols) + ") is read");
  } else if (!rows) {
    throw InputError("Float32MultiArray has no layout: give rows and cols for pad " + json_quoted(pad.pad) +
                     " in topics.yml");
  }
  const std::size_t offset = m.layout.data_offset, n = rows * cols;
  if (offset > m.data.size() || m.data.size() - offset != n)
    throw InputError("Float32MultiArray holds " + std::to_string(m.data.size()) + " values from offset " +
                     std::to_string(offset) + "; " + std::to_string(rows) + " x " + std::to_string(cols) + " needs " +
                     std::to_string(n));
  begin_record(out, t, "tactile");
  out += ",\"pad\":";
  append_json_string(out, pad.pad);
  out += ",\"rows\":" + std::to_string(rows) + ",\"cols\":" + std::to_string(cols) + ",\"values\":[";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out += ',';
    append_finite(out, static_cast<double>(m.data[offset + i]), "value " + std::to_string(i));
  }
  out += "]}";
}

void pose_record(const geometry_msgs::PoseStamped& m, const std::string& mesh, double t, std::string& out) {
  begin_record(out, t, "object_pose");
  if (!mesh.empty()) {
    out += ",\"mesh\":";
    append_json_string(out, mesh);
  }
  const auto& p = m.pose.position;
  const auto& q = m.pose.orientation;
  out += ",\"position\":[";
  append_finite(out, p.x, "position.x"), out += ',', append_finite(out, p.y, "position.y"), out += ',';
  append_finite(out, p.z, "position.z");
  out += "],\"orientation\":[";
  append_finite(out, q.x, "orientation.x"), out += ',', append_finite(out, q.y, "orientation.y"), out += ',';
  append_finite(out, q.z, "orientation.z"), out += ',', append_finite(out, q.w, "orientation.w");
  out += "]}";
}

void hand_record(bool value, bool commanded, double t, std::string& out) {
  begin_record(out, t, "hand");
  out += commanded ? ",\"commanded\":" : ",\"actuated\":";
  out += value ? "true}" : "false}";
}

/// PointCloud2 → finite x, y, z [m]: float32 or float64 fields named x, y and z, little-endian,
/// anywhere in the point; points with a NaN (a pixel without depth) are counted, not kept.
void points_of(const sensor_msgs::PointCloud2& m, Message& out) {
  if (m.is_bigendian) throw InputError("PointCloud2 is big-endian; only little-endian clouds are read");
  struct Field {
    std::uint32_t offset = 0;
    std::uint8_t type = 0;
  } f[3];
  const char* const names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const auto it = std::find_if(m.fields.begin(), m.fields.end(),
                                 [&](const sensor_msgs::PointField& pf) { return pf.name == names[k]; });
    if (it == m.fields.end())
      throw InputError(std::string("PointCloud2 has no field ") + names[k] + "; it needs x, y and z");
    if (it->datatype != sensor_msgs::PointField::FLOAT32 && it->datatype != sensor_msgs::PointField::FLOAT64)
      throw InputError(std::string("PointCloud2 field ") + names[k] + " has datatype " + std::to_string(it->datatype) +
                       "; x, y and z must be FLOAT32 (7) or FLOAT64 (8)");
    const std::uint32_t size = it->datatype == sensor_msgs::PointField::FLOAT32 ? 4 : 8;
    if (std::uint64_t{it->offset} + size > m.point_step)
      throw InputError(std::string("PointCloud2 field ") + names[k] + " at offset " + std::to_string(it->offset) +
                       " does not fit in point_step " + std::to_string(m.point_step));
    f[k] = {it->offset, it->datatype};
  }
  const std::uint64_t width = m.width, height = m.height, step = m.point_step, row = m.row_step;
  if (width && step * width > row)
    throw InputError("PointCloud2 row_step " + std::to_string(row) +
                     " is less than width x point_step = " + std::to_string(step * width));
  if (row * height > m.data.size())
    throw InputError("PointCloud2 data holds " + std::to_string(m.data.size()) + " bytes; height x row_step needs " +
                     std::to_string(row * height));
  out.x.clear(), out.y.clear(), out.z.clear();
  out.x.reserve(width * height), out.y.reserve(width * height), out.z.reserve(width * height);
  const auto read = [&](const std::uint8_t* p, const Field& field) {
    if (field.type == sensor_msgs::PointField::FLOAT32) {
      float v;
      std::memcpy(&v, p + field.offset, sizeof v);
      return static_cast<double>(v);
    }
    double v;
    std::memcpy(&v, p + field.offset, sizeof v);
    return v;
  };
  out.dropped_points = 0;
  for (std::uint64_t r = 0; r < height; ++r)
    for (std::uint64_t c = 0; c < width; ++c) {
      const std::uint8_t* p = m.data.data() + r * row + c * step;
      const double x = read(p, f[0]), y = read(p, f[1]), z = read(p, f[2]);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        ++out.dropped_points;
        continue;
      }
      out.x.push_back(x), out.y.push_back(y), out.z.push_back(z);
    }
}

std::string type_name_of(Role role) {
  switch (role) {
    case Role::kJoints: return "sensor_msgs/JointState";
    case Role::kWrench: return "geometry_msgs/WrenchStamped";
    case Role::kPoints: return "sensor_msgs/PointCloud2";
    case Role::kTactile: return "std_msgs/Float32MultiArray";
    case Role::kObjectPose: return "geometry_msgs/PoseStamped";
    case Role::kCommanded:
    case Role::kActuated: return "std_msgs/Bool";
  }
  return "";
}

const char* role_name(Role role) {
  switch (role) {
    case Role::kJoints: return "joints";
    case Role::kWrench: return "wrench";
    case Role::kPoints: return "points";
    case Role::kTactile: return "tactile";
    case Role::kObjectPose: return "object_pose";
    case Role::kCommanded: return "hand.commanded";
    case Role::kActuated: return "hand.actuated";
  }
  return "";
}

/// Closes a Bag that rosbag failed on, then destroys it; when even the close throws (its destructor
/// would close again and throw), lets it go instead. A read-only Bag closes by fclose alone, which
/// does not fail, so a batch of many damaged bags keeps no descriptors or memory of them.
void close_failed(std::unique_ptr<rosbag::Bag>& bag) {
  try {
    bag->close();
    bag.reset();
  } catch (...) {
    (void)bag.release();
  }
}

}  // namespace

struct SensorReader::Impl {
  std::string path;
  BagTopicMap topics;
  /// rosbag::Bag's destructor closes the bag, and throws when that fails: after a failed call the
  /// Bag is closed first (close_failed), and let go of only when that close throws too.
  std::unique_ptr<rosbag::Bag> bag = std::make_unique<rosbag::Bag>();
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it;
  std::map<std::string, Route> routes;
  std::vector<std::string> notes;
  std::string damage;
  std::vector<std::string> late_notes;  ///< what rosbag said while messages were read, without damage
  std::uint64_t read = 0;
  std::size_t refusals = 0;  ///< what rosbag logged at open about mapped topics: entries it will not load
  std::size_t late_dropped = 0;  ///< rosbag's words while reading beyond kMaxLateNotes
  bool exhausted = false;
  // The reorder buffer: messages by (t, order read). The smallest t leaves once the bag's receipt
  // clock has passed its receipt time by reorder_s, and so does it whenever the oldest message read
  // (by receipt) is overdue, or the buffer holds more than kMaxPendingBytes, or the bag ends. So
  // stamps out of receipt order by up to reorder_s come out in order, and the buffer holds reorder_s
  // of bag time whatever the stamps say (a topic stamped ahead of the others included).
  struct Pending {
    double t;
    std::uint64_t number;
    double receipt_s;
    std::size_t bytes;
    std::shared_ptr<Message> message;
    bool operator>(const Pending& o) const { return t != o.t ? t > o.t : number > o.number; }
  };
  std::priority_queue<Pending, std::vector<Pending>, std::greater<Pending>> pending;
  std::deque<std::pair<std::uint64_t, double>> arrivals;  ///< (number, receipt) of pending messages, by receipt
  std::unordered_set<std::uint64_t> released;  ///< numbers that left before their turn in `arrivals`
  double newest_receipt_s = -1.0;
  std::size_t pending_bytes = 0;  ///< of the messages in the reorder buffer
  std::vector<std::uint8_t> bytes;  ///< a message's serialized bytes, reused

  void convert(const rosbag::MessageInstance& m, Message& out) {
    out = Message{};
    out.number = ++read;
    out.topic = m.getTopic();
    const Route& route = routes.at(out.topic);
    // A topic may have several connections (a merged bag): each message is checked, not only the first.
    if (m.getDataType() != route.expected_type || (m.getMD5Sum() != "*" && m.getMD5Sum() != md5_of(route.role))) {
      out.kind = Message::Kind::kRejected;
      out.t_s = stamp_s(ros::Time(), m.getTime(), false);
      out.error = std::string(role_name(route.role)) + " message: it is a " + m.getDataType() + " (md5 " +
                  m.getMD5Sum() + "); " + role_name(route.role) + " reads " + route.expected_type + " (md5 " +
                  md5_of(route.role) + ")";
      return;
    }
    const bool hs = topics.header_stamps;
    out.t_s = stamp_s(ros::Time(), m.getTime(), false);
    try {
      switch (route.role) {
        case Role::kJoints: {
          const auto msg = read_message<sensor_msgs::JointState>(m, WireType::kJointState, bytes);
          out.t_s = stamp_s(msg.header.stamp, m.getTime(), hs);
          joints_record(msg, out.t_s, out.record);
          break;
        }
        case Role::kWrench: {
          const auto msg = read_message<geometry_msgs::WrenchStamped>(m, WireType::kWrenchStamped, bytes);
          out.t_s = stamp_s(msg.header.stamp, m.getTime(), hs);
          wrench_record(msg, out.t_s, out.record);
          break;
        }
        case Role::kPoints: {
          const auto msg = read_message<sensor_msgs::PointCloud2>(m, WireType::kPointCloud2, bytes);
          out.t_s = stamp_s(msg.header.stamp, m.getTime(), hs);
          points_of(msg, out);
          out.kind = Message::Kind::kPoints;
          out.camera_frame = topics.points.camera_frame;
          break;
        }
        case Role::kTactile: {
          const auto msg = read_message<std_msgs::Float32MultiArray>(m, WireType::kFloat32MultiArray, bytes);
          tactile_record(msg, *route.tactile, out.t_s, out.record);
          break;
        }
        case Role::kObjectPose: {
          const auto msg = read_message<geometry_msgs::PoseStamped>(m, WireType::kPoseStamped, bytes);
          out.t_s = stamp_s(msg.header.stamp, m.getTime(), hs);
          pose_record(msg, topics.object_pose.mesh, out.t_s, out.record);
          break;
        }
        case Role::kCommanded:
        case Role::kActuated: {
          const auto msg = read_message<std_msgs::Bool>(m, WireType::kBool, bytes);
          hand_record(msg.data != 0, route.role == Role::kCommanded, out.t_s, out.record);
          break;
        }
      }
    } catch (const std::bad_alloc&) {  // a cloud larger than memory: this message only
      out.kind = Message::Kind::kRejected;
      out.error =
          std::string(role_name(route.role)) + " message of " + std::to_string(m.size()) + " bytes: out of memory";
      out.record.clear(), std::vector<double>().swap(out.x), std::vector<double>().swap(out.y),
          std::vector<double>().swap(out.z);
    } catch (const std::exception& e) {  // InputError, or bytes rosbag or ROS cannot read
      out.kind = Message::Kind::kRejected;
      out.error = std::string(role_name(route.role)) + " message: " + e.what();
      out.record.clear(), out.x.clear(), out.y.clear(), out.z.clear();
    }
  }
};

SensorReader::SensorReader(const std::string& path, const BagTopicMap& topics) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.path = path;
  s.topics = topics;
  const auto add = [&](const std::string& topic, Role role, const BagTopicMap::Tactile* pad = nullptr) {
    if (!topic.empty()) s.routes.emplace(topic, Route{role, type_name_of(role), pad});
  };
  add(topics.joints, Role::kJoints);
  add(topics.wrench, Role::kWrench);
  add(topics.points.topic, Role::kPoints);
  for (const auto& pad : s.topics.tactile) add(pad.topic, Role::kTactile, &pad);
  add(topics.object_pose.topic, Role::kObjectPose);
  add(topics.hand.commanded, Role::kCommanded);
  add(topics.hand.actuated, Role::kActuated);
  if (s.routes.empty()) throw InputError("the topic map " + topics.file + " maps no topic");
  // Before rosbag, which trusts every length and offset.
  for (const std::uint64_t at : check_bag_structure(path).unpackable_chunks)
    s.notes.push_back("the compressed chunk at byte " + std::to_string(at) +
                      " does not unpack: each of its messages is rejected");
  ConsoleBridgeCapture said(64);  // rosbag's own words (such as a message it will not load) become notes
  const auto pass_on = [&] {
    for (const std::string& text : said.texts()) {
      s.notes.push_back("rosbag: " + text);
      // "Index entry for topic T contains invalid time. This message will not be loaded.": a lost
      // record when T is read.
      for (const auto& [topic, route] : s.routes)
        if (text.find("for topic " + topic + " ") != std::string::npos) ++s.refusals;
    }
    if (said.uncounted())
      s.notes.push_back("rosbag: " + std::to_string(said.uncounted()) + " more messages like these (not counted)");
  };
  try {
    s.bag->open(path, rosbag::bagmode::Read);
    rosbag::View all(*s.bag);
    // topic → type, md5 of its first connection; a topic whose connections disagree is refused.
    std::map<std::string, std::pair<std::string, std::string>> types;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      const auto [it, fresh] = types.emplace(c->topic, std::pair{c->datatype, c->md5sum});
      if (!fresh && it->second != std::pair{c->datatype, c->md5sum} && s.routes.count(c->topic))
        throw InputError("ROS bag '" + path + "': topic " + c->topic + " has connections of two types (" +
                         it->second.first + " and " + c->datatype + "); a mapped topic must carry one");
    }
    std::vector<std::string> wanted;
    for (const auto& [topic, route] : s.routes) {
      const auto t = types.find(topic);
      if (t == types.end()) {
        s.notes.push_back("topic " + topic + " (" + role_name(route.role) + ") is not in the bag");
        continue;
      }
      if (t->second.first != route.expected_type)
        throw InputError("ROS bag '" + path + "': topic " + topic + " carries " + t->second.first +
                         ", but the topic map maps it to " + role_name(route.role) + ", which reads " +
                         route.expected_type);
      if (t->second.second != md5_of(route.role) && t->second.second != "*")
        throw InputError("ROS bag '" + path + "': topic " + topic + "'s " + t->second.first + " has definition md5 " +
                         t->second.second + "; this contactfuse reads " + md5_of(route.role) +
                         " (another version of the message)");
      wanted.push_back(topic);
    }
    for (const auto& [topic, type] : types)
      if (!s.routes.count(topic)) {
        rosbag::View one(*s.bag, rosbag::TopicQuery(topic));
        s.notes.push_back("topic " + topic + " (" + type.first + ", " + std::to_string(one.size()) +
                          " messages) is not in the topic map: not read");
      }
    s.view = std::make_unique<rosbag::View>(*s.bag, rosbag::TopicQuery(wanted));
    s.it = s.view->begin();
    if (wanted.empty()) s.exhausted = true;
  } catch (const InputError&) {
    s.view.reset();
    close_failed(s.bag);
    throw;
  } catch (const std::exception& e) {  // rosbag::BagException and friends
    s.view.reset();
    close_failed(s.bag);
    std::string words;
    for (const std::string& text : said.texts()) words += "; rosbag: " + text;
    throw InputError(
        "ROS bag '" + path + "' cannot be read: " + e.what() + words +
        " (a bag cut short, such as a recording that was killed, has no index: `rosbag reindex` repairs it)");
  }
  pass_on();
}

SensorReader::~SensorReader() = default;

bool SensorReader::next(Message& out) {
  Impl& s = *impl_;
  ConsoleBridgeCapture said(8);
  struct PassOn {  // what rosbag says while reading goes with the damage, or after the notes
    ConsoleBridgeCapture& said;
    Impl& s;
    ~PassOn() {
      for (const std::string& text : said.texts())
        if (!s.damage.empty())
          s.damage += "; rosbag: " + text;
        else if (s.late_notes.size() < kMaxLateNotes)
          s.late_notes.push_back("rosbag: " + text);
        else
          ++s.late_dropped;
      s.late_dropped += said.uncounted();
    }
  } pass_on{said, s};
  const auto due = [&] {
    const Impl::Pending& top = s.pending.top();
    while (!s.arrivals.empty() && s.released.erase(s.arrivals.front().first)) s.arrivals.pop_front();
    const double limit = s.newest_receipt_s - s.topics.reorder_s;
    return top.receipt_s <= limit || (!s.arrivals.empty() && s.arrivals.front().second <= limit) ||
           s.pending_bytes > kMaxPendingBytes;
  };
  while (!s.exhausted && (s.pending.empty() || !due())) {
    try {
      if (s.it == s.view->end()) {
        s.exhausted = true;
        break;
      }
      auto message = std::make_shared<Message>();
      s.convert(*s.it, *message);
      const ros::Time receipt = s.it->getTime();
      const double receipt_s = static_cast<double>(receipt.sec) + static_cast<double>(receipt.nsec) / 1e9;
      const std::size_t bytes = sizeof(Message) + sizeof(Impl::Pending) + 2 * sizeof(void*) +
                                message->record.capacity() + message->topic.capacity() + message->error.capacity() +
                                24 * message->x.capacity();
      s.newest_receipt_s = std::max(s.newest_receipt_s, receipt_s);
      s.pending_bytes += bytes;
      s.arrivals.emplace_back(message->number, receipt_s);
      s.pending.push({message->t_s, message->number, receipt_s, bytes, std::move(message)});
      ++s.it;
    } catch (const std::exception& e) {  // the index or a chunk rosbag cannot read: the bag ends there
      s.damage = std::string("reading stopped after message ") + std::to_string(s.read) + ": " + e.what();
      s.exhausted = true;
    }
  }
  if (s.pending.empty()) return false;
  out = std::move(*s.pending.top().message);
  s.pending_bytes -= s.pending.top().bytes;
  if (!s.arrivals.empty() && s.arrivals.front().first == out.number)
    s.arrivals.pop_front();
  else
    s.released.insert(out.number);
  s.pending.pop();
  return true;
}

const std::string& SensorReader::damage() const { return impl_->damage; }
const std::vector<std::string>& SensorReader::notes() const { return impl_->notes; }
const std::vector<std::string>& SensorReader::late_notes() const { return impl_->late_notes; }
std::size_t SensorReader::rosbag_refusals() const { return impl_->refusals; }
std::size_t SensorReader::late_uncounted() const { return impl_->late_dropped; }

struct FrameWriter::Impl {
  std::string path;
  /// As in SensorReader: after rosbag fails, the Bag is let go of, not destroyed (its destructor
  /// would close it again and throw).
  std::unique_ptr<rosbag::Bag> bag = std::make_unique<rosbag::Bag>();
  bool open = false;
  [[noreturn]] void fail(const std::string& what, const std::exception& e) {
    open = false;
    (void)bag.release();
    throw OutputError(what + " ROS bag '" + path + "' failed: " + e.what());
  }
};

FrameWriter::FrameWriter(const std::string& path, const std::string& name) : impl_(std::make_unique<Impl>()) {
  impl_->path = name;
  try {
    impl_->bag->open(path, rosbag::bagmode::Write);
    impl_->open = true;
  } catch (const std::exception& e) {
    impl_->fail("creating", e);
  }
}

FrameWriter::~FrameWriter() {
  if (impl_ && impl_->open) try {
      impl_->bag->close();
    } catch (...) {  // a destructor does not throw (close() reports); the Bag must not close again
      (void)impl_->bag.release();
    }
}

void FrameWriter::write(double t_s, const std::string& frame_id, const std::vector<MarkerSphere>& contacts,
                        const std::vector<float>& voxels) {
  if (!impl_->open) throw OutputError("ROS bag '" + impl_->path + "' is closed");
  if (!(t_s >= 0.0 && t_s < 4294967295.0))
    throw OutputError("ROS bag '" + impl_->path + "': a frame at t = " + format_number(t_s) +
                      " s has no ROS time (0 to 2^32 s)");
  ros::Time stamp;
  stamp.fromSec(t_s);
  if (stamp < ros::TIME_MIN) stamp = ros::TIME_MIN;  // rosbag refuses time 0: a frame at t = 0 is at 1 ns
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker clear;
  clear.header.frame_id = frame_id, clear.header.stamp = stamp;
  clear.ns = "contacts";
  clear.action = visualization_msgs::Marker::DELETEALL;
  markers.markers.push_back(clear);
  for (const MarkerSphere& c : contacts) {
    visualization_msgs::Marker m;
    m.header = clear.header;
    m.ns = "contacts", m.id = c.id;
    m.type = visualization_msgs::Marker::SPHERE, m.action = visualization_msgs::Marker::ADD;
    m.pose.position.x = c.x, m.pose.position.y = c.y, m.pose.position.z = c.z;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = c.diameter_m;
    m.color.r = c.r, m.color.g = c.g, m.color.b = c.b, m.color.a = c.a;
    markers.markers.push_back(m);
  }
  sensor_msgs::PointCloud2 cloud;
  cloud.header = clear.header;
  const char* const names[5] = {"x", "y", "z", "likelihood", "candidate"};
  for (std::uint32_t k = 0; k < 5; ++k) {
    sensor_msgs::PointField f;
    f.name = names[k], f.offset = 4 * k, f.datatype = sensor_msgs::PointField::FLOAT32, f.count = 1;
    cloud.fields.push_back(f);
  }
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(voxels.size() / 5);
  cloud.point_step = 20, cloud.row_step = 20 * cloud.width;
  cloud.is_bigendian = false, cloud.is_dense = true;
  cloud.data.resize(voxels.size() * sizeof(float));
  if (!voxels.empty()) std::memcpy(cloud.data.data(), voxels.data(), cloud.data.size());
  try {
    impl_->bag->write("/contactfuse/contacts", stamp, markers);
    impl_->bag->write("/contactfuse/hypotheses", stamp, cloud);
  } catch (const std::exception& e) {
    impl_->fail("writing", e);
  }
}

void FrameWriter::close() {
  if (!impl_->open) return;
  try {
    impl_->bag->close();
    impl_->open = false;
  } catch (const std::exception& e) {
    impl_->fail("closing", e);
  }
}

}  // namespace rosbag_io
}  // namespace contactfuse
