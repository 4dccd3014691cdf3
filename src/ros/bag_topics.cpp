// topics.yml (contactfuse/ros/bag_topics.hpp): strict keys, every topic absolute and used once.
#include "contactfuse/ros/bag_topics.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>

#include "contactfuse/core/errors.hpp"
#include "util/yaml_reader.hpp"

namespace contactfuse {

BagTopicMap load_bag_topic_map(const std::string& path) {
  YamlReader<ConfigError> r(path, "topic map");
  BagTopicMap map;
  map.file = path;
  std::map<std::string, int> used;  // topic → line, so that no topic feeds two sensors
  const auto topic = [&](const YAML::Node& n, const std::string& what) {
    if (!n.IsScalar()) r.fail(n, what + " must be a topic name");
    std::string name = n.Scalar();
    if (name.empty() || name.front() != '/')
      r.fail(n, what + " must be a topic name starting with '/', got '" + name + "'");
    const auto [at, fresh] = used.emplace(name, n.Mark().line + 1);
    if (!fresh) r.fail(n, "topic " + name + " is mapped twice (first at line " + std::to_string(at->second) + ")");
    return name;
  };
  // A sensor's entry: its topic alone, or a map of `topic` and the sensor's other keys.
  const auto entry = [&](const YAML::Node& n, const std::string& what, std::initializer_list<const char*> keys) {
    if (n.IsScalar()) return topic(n, what);
    r.known_keys(n, what, keys);
    if (!n["topic"]) r.fail(n, what + " needs 'topic'");
    return topic(n["topic"], what + ".topic");
  };
  const YAML::Node& root = r.root();
  if (!root || root.IsNull()) r.fail(root, "the topic map is empty: map at least one topic (docs/ros.md)");
  r.guarded([&] {
    r.fields(root, "topic map",
             {{"joints", [&](const YAML::Node& n) { map.joints = topic(n, "joints"); }},
              {"wrench", [&](const YAML::Node& n) { map.wrench = topic(n, "wrench"); }},
              {"points",
               [&](const YAML::Node& n) {
                 map.points.topic = entry(n, "points", {"topic", "frame"});
                 if (n.IsMap() && n["frame"]) {
                   const std::string frame = r.as<std::string>(n["frame"], "points.frame");
                   if (frame != "camera" && frame != "root")
                     r.fail(n["frame"], "points.frame must be camera or root, got '" + frame + "'");
                   map.points.camera_frame = frame == "camera";
                 }
               }},
              {"tactile",
               [&](const YAML::Node& n) {
                 if (!n.IsMap()) r.fail(n, "tactile must map pad names to topics");
                 r.no_repeated_keys(n, "tactile");
                 for (const auto& item : n) {
                   BagTopicMap::Tactile t;
                   t.pad = r.as<std::string>(item.first, "tactile pad name");
                   const YAML::Node& v = item.second;
                   const std::string what = "tactile." + t.pad;
                   t.topic = entry(v, what, {"topic", "rows", "cols"});
                   if (v.IsMap()) {
                     if (!v["rows"] != !v["cols"]) r.fail(v, what + " needs both rows and cols, or neither");
                     if (v["rows"]) {
                       t.rows = r.as<int>(v["rows"], what + ".rows");
                       t.cols = r.as<int>(v["cols"], what + ".cols");
                       if (t.rows < 1 || t.cols < 1 || t.rows > 4096 || t.cols > 4096)
                         r.fail(v, what + ": rows and cols must be in [1, 4096]");
                     }
                   }
                   map.tactile.push_back(std::move(t));
                 }
               }},
              {"object_pose",
               [&](const YAML::Node& n) {
                 map.object_pose.topic = entry(n, "object_pose", {"topic", "mesh"});
                 if (n.IsMap() && n["mesh"]) {  // relative to this file's folder, as a config's paths are
                   const std::string mesh = r.as<std::string>(n["mesh"], "object_pose.mesh");
                   if (mesh.empty()) r.fail(n["mesh"], "object_pose.mesh is empty");
                   r.path(map.object_pose.mesh)(n["mesh"]);
                   // Absolute: records made from the bag are used, and converted logs read, from elsewhere.
                   std::error_code error;
                   const std::filesystem::path absolute = std::filesystem::absolute(map.object_pose.mesh, error);
                   if (!error) map.object_pose.mesh = absolute.lexically_normal().string();
                 }
               }},
              {"hand",
               [&](const YAML::Node& n) {
                 r.known_keys(n, "hand", {"commanded", "actuated"});
                 if (n["commanded"]) map.hand.commanded = topic(n["commanded"], "hand.commanded");
                 if (n["actuated"]) map.hand.actuated = topic(n["actuated"], "hand.actuated");
               }},
              {"stamps",
               [&](const YAML::Node& n) {
                 const std::string s = r.as<std::string>(n, "stamps");
                 if (s != "header" && s != "bag") r.fail(n, "stamps must be header or bag, got '" + s + "'");
                 map.header_stamps = s == "header";
               }},
              {"reorder_s", [&](const YAML::Node& n) {
                 map.reorder_s = r.as<double>(n, "reorder_s");
                 if (!(map.reorder_s >= 0.0 && map.reorder_s <= 60.0)) r.fail(n, "reorder_s must be in [0, 60] s");
               }}});
  });
  if (used.empty()) r.fail(root, "the topic map maps no topic (docs/ros.md)");
  return map;
}

bool is_ros_bag(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  static constexpr char kMagic[] = "#ROSBAG V";  // then the version: rosbag reads 1.2 and 2.0
  char head[sizeof kMagic - 1] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(head, sizeof head);
  return in.gcount() == static_cast<std::streamsize>(sizeof head) && std::memcmp(head, kMagic, sizeof head) == 0;
}

}  // namespace contactfuse
