// Robot model: URDF through urdfdom, forward kinematics with Eigen, sphere model from cuRobo-style YAML.
#include "contactfuse/model/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <queue>
#include <sstream>

#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include "util/console_capture.hpp"
#include "util/enum_table.hpp"
#include "util/file_reading.hpp"
#include "util/yaml_reader.hpp"

namespace contactfuse {
namespace {

constexpr EnumName<JointType> kJointTypeNames[] = {{JointType::kFixed, "fixed"},
                                                   {JointType::kRevolute, "revolute"},
                                                   {JointType::kContinuous, "continuous"},
                                                   {JointType::kPrismatic, "prismatic"}};

/// A URDF this large is not a robot description (the shipped one is 20 KB).
constexpr std::uintmax_t kMaxUrdfBytes = std::uintmax_t{64} << 20;

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z));
  t.rotate(Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z).normalized());
  return t;
}

// tinyxml (under urdfdom) recurses once an element level and has no limit of its own: 1e5 nested
// elements overflow the stack. A URDF goes 5 or 6 levels deep (robot, link, visual, geometry, mesh).
constexpr int kMaxXmlDepth = 100;

/// Throws when elements nest deeper than kMaxXmlDepth. A linear scan of the text before any parsing:
/// comments, CDATA, declarations and self-closing tags do not nest, and '>' may occur in quoted values.
/// Malformed text is left for the parser to reject.
void check_xml_depth(const std::string& xml, const std::string& file) {
  int depth = 0;
  const auto skip_past = [&](std::size_t from, const char* end) {
    const std::size_t at = xml.find(end, from);
    return at == std::string::npos ? xml.size() : at + std::char_traits<char>::length(end);
  };
  for (std::size_t i = xml.find('<'); i < xml.size(); i = xml.find('<', i)) {
    if (xml.compare(i, 4, "<!--") == 0) {
      i = skip_past(i + 4, "-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_past(i + 9, "]]>");
    } else if (xml.compare(i, 2, "<?") == 0) {
      i = skip_past(i + 2, "?>");
    } else if (xml.compare(i, 2, "<!") == 0) {
      i = skip_past(i + 2, ">");
    } else if (xml.compare(i, 2, "</") == 0) {
      depth = std::max(depth - 1, 0);
      i = skip_past(i + 2, ">");
    } else {  // a start tag: find its '>' outside quoted attribute values
      char quote = 0;
      std::size_t j = i + 1;
      for (; j < xml.size() && (quote || xml[j] != '>'); ++j)
        if (quote ? xml[j] == quote : xml[j] == '"' || xml[j] == '\'') quote = quote ? 0 : xml[j];
      if (j >= xml.size()) return;
      if (xml[j - 1] != '/' && ++depth > kMaxXmlDepth)
        throw ModelError(file + ": XML elements nested more than " + std::to_string(kMaxXmlDepth) + " deep (at byte " +
                         std::to_string(i) + "); a URDF needs a handful of levels");
      i = j + 1;
    }
  }
}

/// What urdfdom said while a URDF was parsed (util/console_capture.hpp), for the refusal's message.
class UrdfMessages {
 public:
  /// " (urdfdom: first; second)", or nothing when it said nothing.
  [[nodiscard]] std::string reason() const {
    const std::vector<std::string>& texts = capture_.texts();
    if (texts.empty()) return "";
    std::string out = " (urdfdom: ";
    for (std::size_t i = 0; i < texts.size(); ++i) out += (i ? "; " : "") + texts[i];
    return out + ")";
  }

 private:
  ConsoleBridgeCapture capture_;
};

/// Throws at the first byte that is not UTF-8 text, or at a NUL. tinyxml (under urdfdom) steps over a
/// name's characters by the length their first byte announces: a sequence cut off at the end of the
/// text stepped past its terminator and read beyond the buffer (fuzz_urdf found it, 2026-12-25), and
/// a NUL would end the text tinyxml sees early, the rest silently unread. Strict UTF-8 (no overlong
/// forms, surrogates or code points past U+10FFFF), as XML 1.0 asks of a document that declares no
/// other encoding.
void check_utf8_text(const std::string& xml, const std::string& file) {
  const auto* p = reinterpret_cast<const unsigned char*>(xml.data());
  const std::size_t n = xml.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char b = p[i];
    std::size_t length = 0;
    unsigned char low = 0x80, high = 0xBF;  // the second byte's range
    if (b == 0) {
      throw ModelError(file + ": a NUL byte at byte " + std::to_string(i) + "; a URDF is UTF-8 text");
    } else if (b < 0x80) {
      ++i;
      continue;
    } else if (b >= 0xC2 && b <= 0xDF) {
      length = 2;
    } else if (b >= 0xE0 && b <= 0xEF) {
      length = 3, low = b == 0xE0 ? 0xA0 : 0x80, high = b == 0xED ? 0x9F : 0xBF;
    } else if (b >= 0xF0 && b <= 0xF4) {
      length = 4, low = b == 0xF0 ? 0x90 : 0x80, high = b == 0xF4 ? 0x8F : 0xBF;
    }
    bool valid = length != 0 && i + length <= n && p[i + 1] >= low && p[i + 1] <= high;
    for (std::size_t k = 2; valid && k < length; ++k) valid = p[i + k] >= 0x80 && p[i + k] <= 0xBF;
    if (!valid)
      throw ModelError(file + ": not UTF-8 text at byte " + std::to_string(i) +
                       (i + length > n && length != 0 ? " (a character cut off at the end)" : "") +
                       "; a URDF is read as UTF-8 (convert it, e.g. iconv -f latin1 -t utf-8)");
    i += length;
  }
}

/// urdfdom's model of `xml`. Throws, with what urdfdom said into `messages`, when it refuses the text,
/// and when the model has no root: the walk over the tree starts there.
urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& file,
                                         const UrdfMessages& messages) {
  urdf::ModelInterfaceSharedPtr urdf;
  try {
    urdf = urdf::parseURDF(xml);
  } catch (const std::exception& e) {  // some malformed values throw from inside urdfdom
    throw ModelError(file + ": not a valid URDF robot description (" + e.what() + ")" + messages.reason());
  }
  if (!urdf) throw ModelError(file + ": not a valid URDF robot description" + messages.reason());
  if (!urdf->getRoot()) throw ModelError(file + ": URDF has no root link");
  return urdf;
}

/// RobotLink::collision of a link: its first <collision> geometry, for messages only; "" when none.
std::string collision_description(const urdf::Link& link) {
  const urdf::CollisionSharedPtr c =
      link.collision ? link.collision : (link.collision_array.empty() ? nullptr : link.collision_array.front());
  if (!c || !c->geometry) return "";
  switch (c->geometry->type) {
    case urdf::Geometry::MESH: return "mesh '" + static_cast<const urdf::Mesh&>(*c->geometry).filename + "'";
    case urdf::Geometry::BOX: return "box";
    case urdf::Geometry::CYLINDER: return "cylinder";
    case urdf::Geometry::SPHERE: return "sphere";
  }
  return "";  // a geometry type newer than this switch: described as none
}

/// Appends link `name` of `robot` under the next index, reached through joint `parent_joint` (-1: the root).
void add_link(const urdf::ModelInterface& robot, const std::string& name, int parent_joint,
              std::vector<RobotLink>& links, std::unordered_map<std::string, int>& link_by_name) {
  link_by_name.emplace(name, static_cast<int>(links.size()));
  const urdf::LinkConstSharedPtr link = robot.getLink(name);
  links.push_back(RobotLink{name, parent_joint, link ? collision_description(*link) : ""});
}

/// The child link of joint `j` below `parent`. Throws unless the walk meets it for the first time:
/// urdfdom accepts a joint back to its own link, cycles and links with two parents once there is a
/// root, and a child link it does not have.
urdf::LinkConstSharedPtr new_child_link(const urdf::ModelInterface& robot, const urdf::Joint& j,
                                        const urdf::Link& parent, const std::string& file,
                                        const std::vector<RobotLink>& links, const std::vector<RobotJoint>& joints,
                                        const std::unordered_map<std::string, int>& link_by_name) {
  if (j.child_link_name == parent.name)
    throw ModelError(file + ": joint '" + j.name + "' has link '" + parent.name + "' as both parent and child");
  if (const auto seen = link_by_name.find(j.child_link_name); seen != link_by_name.end()) {
    const int before = links[static_cast<std::size_t>(seen->second)].parent_joint;
    throw ModelError(file + ": joint '" + j.name + "' leads back to link '" + j.child_link_name + "', which " +
                     (before < 0 ? std::string("is the root")
                                 : "joint '" + joints[static_cast<std::size_t>(before)].name + "' already reaches") +
                     ": the joints must form a tree (no cycles, one parent a link)");
  }
  urdf::LinkConstSharedPtr child = robot.getLink(j.child_link_name);
  if (!child) throw ModelError(file + ": joint '" + j.name + "' names unknown link '" + j.child_link_name + "'");
  return child;
}

/// Our type of URDF joint `j`; throws for the types forward kinematics does not move.
JointType joint_type_of(const urdf::Joint& j, const std::string& file) {
  switch (j.type) {
    case urdf::Joint::FIXED: return JointType::kFixed;
    case urdf::Joint::REVOLUTE: return JointType::kRevolute;
    case urdf::Joint::CONTINUOUS: return JointType::kContinuous;
    case urdf::Joint::PRISMATIC: return JointType::kPrismatic;
    default:
      throw ModelError(file + ": joint '" + j.name +
                       "' is floating, planar or unknown; supported are fixed, "
                       "revolute, continuous and prismatic");
  }
}

/// Whether joint `j`'s <mimic> is followed: a fixed joint has no value to take from its leader.
bool follows_mimic(const urdf::Joint& j, JointType type) { return j.mimic && type != JointType::kFixed; }

/// Joint `j` as ours, checked: name, type, origin, unit axis, limits and mimic rule. Its links and
/// mimic leader are indices the walk and resolve_mimic_leaders fill in.
RobotJoint joint_from_urdf(const urdf::Joint& j, const std::string& file) {
  RobotJoint joint;
  joint.name = j.name;
  joint.type = joint_type_of(j, file);
  joint.origin = to_isometry(j.parent_to_joint_origin_transform);
  const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (joint.type != JointType::kFixed) {
    if (!(axis.norm() > 0.0)) throw ModelError(file + ": joint '" + j.name + "' has a zero axis");
    joint.axis = axis.normalized();
  }
  if ((joint.type == JointType::kRevolute || joint.type == JointType::kPrismatic) && j.limits) {
    joint.limited = true;
    joint.lower = j.limits->lower;
    joint.upper = j.limits->upper;
    if (!(joint.lower <= joint.upper))
      throw ModelError(file + ": joint '" + j.name + "' has lower limit above upper limit");
  }
  if (follows_mimic(j, joint.type)) {
    joint.mimic_multiplier = j.mimic->multiplier;
    joint.mimic_offset = j.mimic->offset;
    if (!std::isfinite(joint.mimic_multiplier) || !std::isfinite(joint.mimic_offset))
      throw ModelError(file + ": joint '" + j.name + "' has a mimic multiplier or offset that is not finite");
  }
  return joint;
}

/// A <mimic> joint's index and the name of the joint it follows, in the order the walk met them.
using MimicNames = std::vector<std::pair<int, std::string>>;

/// Sets each <mimic> joint's mimic_of; throws for a leader the URDF does not have or that is fixed.
void resolve_mimic_leaders(const MimicNames& mimics, const std::unordered_map<std::string, int>& joint_by_name,
                           const std::string& file, std::vector<RobotJoint>& joints) {
  for (const auto& [follower, leader_name] : mimics) {
    RobotJoint& joint = joints[static_cast<std::size_t>(follower)];
    const auto found = joint_by_name.find(leader_name);
    if (found == joint_by_name.end())
      throw ModelError(file + ": joint '" + joint.name + "' mimics joint '" + leader_name +
                       "', which is not in the URDF");
    const int leader = found->second;
    if (joints[static_cast<std::size_t>(leader)].type == JointType::kFixed)
      throw ModelError(file + ": joint '" + joint.name + "' mimics joint '" + leader_name + "', which is fixed");
    joint.mimic_of = leader;
  }
}

/// The <mimic> joints, each after the joint it follows (a follower may lead another), for
/// joint_positions to fill in one pass; throws for a ring of mimics, which has no first value.
std::vector<int> mimic_order(const MimicNames& mimics, const std::vector<RobotJoint>& joints, const std::string& file) {
  std::vector<int> order;
  std::vector<char> placed(joints.size(), 0);
  for (std::size_t j = 0; j < joints.size(); ++j) placed[j] = joints[j].mimic_of < 0;
  for (bool progress = true; progress;) {
    progress = false;
    for (const auto& [follower, name] : mimics) {
      const auto f = static_cast<std::size_t>(follower);
      if (placed[f] || !placed[static_cast<std::size_t>(joints[f].mimic_of)]) continue;
      placed[f] = 1, progress = true;
      order.push_back(follower);
    }
  }
  if (order.size() != mimics.size())
    throw ModelError(file + ": the <mimic> joints follow each other in a ring; one of them must move on its own");
  return order;
}

using SphereReader = YamlReader<ModelError>;

/// cuRobo keeps the spheres in a file of their own, named (by `spheres`, a scalar) relative to the
/// config at `path`: that file opened and checked, `spheres` set to its collision_spheres.
SphereReader open_sphere_file(const SphereReader& r, const std::string& path, YAML::Node& spheres) {
  const std::filesystem::path named(r.as<std::string>(spheres, "collision_spheres"));
  // Relative to the config itself: a symlink to cuRobo's file finds cuRobo's spheres folder.
  std::error_code error;
  const std::filesystem::path real = std::filesystem::canonical(path, error);
  const std::filesystem::path folder = (error ? std::filesystem::path(path) : real).parent_path();
  const std::string file = named.is_absolute() ? named.string() : (folder / named).string();
  SphereReader other(file, "sphere file", RobotModel::kMaxSphereFileBytes);
  if (!other.root().IsMap()) throw ModelError(file + ": expected a map with 'collision_spheres'");
  other.known_keys(other.root(), "the sphere file", {"collision_spheres", "robot"});  // cuRobo's files name their robot
  spheres = other.root()["collision_spheres"];
  if (!spheres) throw ModelError(file + ": no 'collision_spheres' map of link names");
  return other;
}

/// One `{center: [x, y, z], radius: r}`; nothing for a disabled sphere (cuRobo's radius < 0).
std::optional<LinkSphere> read_sphere(const SphereReader& in, const YAML::Node& s) {
  in.known_keys(s, "a sphere", {"center", "radius"});
  const YAML::Node c = s["center"], radius = s["radius"];
  if (!c || !c.IsSequence() || c.size() != 3 || !radius || !radius.IsScalar())
    in.fail(s, "a sphere needs center: [x, y, z] and radius: r");
  LinkSphere sphere;
  try {
    sphere.center_m = {c[0].as<double>(), c[1].as<double>(), c[2].as<double>()};
    sphere.radius_m = radius.as<double>();
  } catch (const YAML::Exception&) {
    in.fail(s, "sphere center and radius must be numbers");
  }
  if (!sphere.center_m.allFinite() || !std::isfinite(sphere.radius_m))
    in.fail(s, "sphere center and radius must be finite");
  if (sphere.radius_m < 0.0) return std::nullopt;
  return sphere;
}

/// The robot is its spheres: a link the URDF gives collision geometry but the sphere model leaves
/// without spheres cannot be touched, and a user converting a URDF should hear which ones (20 named).
void warn_of_links_without_spheres(const std::string& path, const std::vector<RobotLink>& links,
                                   const std::vector<std::vector<LinkSphere>>& spheres, SphereLoadReport& report) {
  std::size_t bare = 0;
  for (std::size_t l = 0; l < links.size(); ++l) {
    if (links[l].collision.empty() || !spheres[l].empty()) continue;
    if (++bare <= 20)
      report.warnings.push_back(
          path + ": link '" + links[l].name + "' has collision geometry in the URDF (" + links[l].collision +
          ") but no spheres: contactfuse models the robot by its spheres only (URDF meshes are not "
          "read), so no contact on it can be found; give it spheres (docs/robot.md)");
  }
  if (bare > 20)
    report.warnings.push_back(path + ": " + std::to_string(bare - 20) +
                              " more links with collision geometry and no spheres");
}

}  // namespace

const char* to_string(JointType type) { return name_of(kJointTypeNames, type); }

RobotModel RobotModel::from_urdf_file(const std::string& path) {
  return from_urdf_string(read_regular_file<ModelError>(path, kMaxUrdfBytes, "URDF file"), path);
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& file) {
  check_utf8_text(xml, file);
  check_xml_depth(xml, file);
  // urdfdom says why it refuses a file through console_bridge, on stderr: its words are caught here
  // and carried by our error instead. Handler and level are process-wide, so both are put back.
  UrdfMessages messages;
  const urdf::ModelInterfaceSharedPtr urdf = parse_urdf(xml, file, messages);

  RobotModel model;
  model.name_ = urdf->getName();
  model.source_ = file;
  // Breadth-first from the root: joints come parents first, which is the order FK walks them, and a
  // link's index is above its parent's. Each link is reached once: urdfdom accepts joints that go round
  // in a cycle or give a link two parents as long as there is a root, and the walk must not follow them.
  MimicNames mimics;
  std::queue<std::pair<urdf::LinkConstSharedPtr, int>> todo;  // a link and its index
  todo.push({urdf->getRoot(), 0});
  add_link(*urdf, urdf->getRoot()->name, -1, model.links_, model.link_by_name_);
  while (!todo.empty()) {
    const auto [link, parent] = todo.front();
    todo.pop();
    for (const urdf::JointSharedPtr& j : link->child_joints) {
      const urdf::LinkConstSharedPtr child =
          new_child_link(*urdf, *j, *link, file, model.links_, model.joints_, model.link_by_name_);
      RobotJoint joint = joint_from_urdf(*j, file);
      const int index = static_cast<int>(model.joints_.size());
      // Its leader may come later in the walk: resolved once every joint has its index.
      if (follows_mimic(*j, joint.type)) mimics.push_back({index, j->mimic->joint_name});
      joint.parent_link = parent;
      joint.child_link = static_cast<int>(model.links_.size());
      todo.push({child, joint.child_link});
      add_link(*urdf, j->child_link_name, index, model.links_, model.link_by_name_);
      model.joint_by_name_.emplace(joint.name, index);
      model.joints_.push_back(joint);
    }
  }
  resolve_mimic_leaders(mimics, model.joint_by_name_, file, model.joints_);
  model.mimic_order_ = mimic_order(mimics, model.joints_, file);
  model.spheres_.resize(model.links_.size());
  return model;
}

SphereLoadReport RobotModel::load_sphere_yaml(const std::string& path, const SphereLoadOptions& options) {
  using Reader = SphereReader;
  const Reader r(path, "sphere model file", kMaxSphereFileBytes);
  const YAML::Node& root = r.root();
  if (!root.IsMap()) throw ModelError(path + ": expected a map with 'collision_spheres' (or a cuRobo robot_cfg)");
  SphereLoadReport report;
  std::vector<std::vector<LinkSphere>> loaded(links_.size());
  r.guarded([&] {
    // Our format: collision_spheres (and collision_link_names) at the top, nothing else. cuRobo's robot
    // config: the same two under robot_cfg: kinematics:, among keys of cuRobo's own that are not ours
    // to check.
    YAML::Node holder = root;
    if (const YAML::Node cfg = root["robot_cfg"]) {
      holder = cfg["kinematics"];
      if (!holder || !holder.IsMap())
        r.fail(cfg, "a cuRobo robot_cfg needs a 'kinematics' map holding collision_spheres");
    } else {
      r.known_keys(root, "the sphere model", {"collision_spheres", "collision_link_names", "robot"});
    }
    std::optional<std::vector<std::string>> keep;  // collision_link_names: only these links' spheres
    if (const YAML::Node names = holder["collision_link_names"]; names && !names.IsNull()) {
      if (!names.IsSequence()) r.fail(names, "collision_link_names must be a list of link names");
      keep = r.as<std::vector<std::string>>(names, "collision_link_names");
      for (const std::string& name : *keep)
        if (link_index(name) < 0)
          report.warnings.push_back(r.where(names) + "collision_link_names names link '" + name +
                                    "', which is not in the URDF " + source_);
    }
    YAML::Node spheres = holder["collision_spheres"];
    if (!spheres) r.fail(holder, "no 'collision_spheres' map of link names");
    std::optional<Reader> other;  // cuRobo's spheres file, when the config names one
    if (spheres.IsScalar()) other.emplace(open_sphere_file(r, path, spheres));
    const Reader* in = other ? &*other : &r;
    if (!spheres.IsMap()) in->fail(spheres, "collision_spheres must be a map of link names to lists of spheres");
    in->no_repeated_keys(spheres, "collision_spheres");
    std::size_t sphere_count = 0;  // enabled spheres of the links used
    in->guarded([&] {
      for (const auto& entry : spheres) {
        const std::string link = in->as<std::string>(entry.first, "a link name");
        if (!entry.second.IsSequence()) in->fail(entry.second, "spheres of '" + link + "' must be a list");
        // cuRobo uses only the spheres of collision_link_names: the others are not ours to check.
        if (keep && std::find(keep->begin(), keep->end(), link) == keep->end()) {
          ++report.links_left_out;
          continue;
        }
        std::vector<LinkSphere> list;
        const bool known = link_index(link) >= 0;
        for (const YAML::Node& s : entry.second) {
          const std::optional<LinkSphere> sphere = read_sphere(*in, s);
          if (!sphere) {  // cuRobo's convention: a disabled sphere
            ++report.disabled_spheres;
            continue;
          }
          if (known && ++sphere_count > kMaxSpheres)  // a link the URDF lacks is left out (below)
            in->fail(s, "more than " + std::to_string(kMaxSpheres) + " spheres: a sphere model may have at most " +
                            std::to_string(kMaxSpheres) + " (every generator measures its points against each)");
          list.push_back(*sphere);
        }
        const int index = link_index(link);
        if (index < 0) {
          // Sphere files are shared between variants of a robot (with and without a gripper, ...).
          if (options.strict_links) in->fail(entry.first, "link '" + link + "' is not in the URDF " + source_);
          report.warnings.push_back(in->where(entry.first) + "link '" + link + "' is not in the URDF " + source_ +
                                    ": its " + std::to_string(list.size()) + " spheres are left out");
          continue;
        }
        auto& to = loaded[static_cast<std::size_t>(index)];
        to.insert(to.end(), list.begin(), list.end());
      }
    });
  });  // e.g. a link name that is not a scalar: FILE:LINE from yaml-cpp
  spheres_ = std::move(loaded);  // all or nothing
  warn_of_links_without_spheres(path, links_, spheres_, report);
  return report;
}

std::vector<std::string> RobotModel::links_in_subtree(int top) const {
  std::vector<std::string> out;
  if (top < 0 || static_cast<std::size_t>(top) >= links_.size()) return out;
  // One pass: a link's parent has a lower index (breadth-first order), so it is decided before the link.
  std::vector<char> below(links_.size(), 0);
  below[static_cast<std::size_t>(top)] = 1;
  out.push_back(links_[static_cast<std::size_t>(top)].name);
  for (std::size_t l = static_cast<std::size_t>(top) + 1; l < links_.size(); ++l) {
    const int joint = links_[l].parent_joint;
    if (joint >= 0 && below[static_cast<std::size_t>(joints_[static_cast<std::size_t>(joint)].parent_link)]) {
      below[l] = 1;
      out.push_back(links_[l].name);
    }
  }
  return out;
}

std::vector<std::string> RobotModel::links_moved_by(int joint) const {
  if (joint < 0 || static_cast<std::size_t>(joint) >= joints_.size()) return {};
  // The joint and its followers: mimic_order_ puts each follower after the joint it follows.
  std::vector<char> moving(joints_.size(), 0);
  moving[static_cast<std::size_t>(joint)] = 1;
  for (const int follower : mimic_order_)
    if (moving[static_cast<std::size_t>(joints_[static_cast<std::size_t>(follower)].mimic_of)])
      moving[static_cast<std::size_t>(follower)] = 1;
  std::vector<char> below(links_.size(), 0);
  for (std::size_t j = 0; j < joints_.size(); ++j)
    if (moving[j]) below[static_cast<std::size_t>(joints_[j].child_link)] = 1;
  std::vector<std::string> out;
  for (std::size_t l = 0; l < links_.size(); ++l) {  // a parent link before its children (breadth-first)
    const int parent = links_[l].parent_joint;
    if (parent >= 0 && below[static_cast<std::size_t>(joints_[static_cast<std::size_t>(parent)].parent_link)])
      below[l] = 1;
    if (below[l]) out.push_back(links_[l].name);
  }
  return out;
}

int RobotModel::link_index(const std::string& name) const {
  const auto it = link_by_name_.find(name);
  return it == link_by_name_.end() ? -1 : it->second;
}

int RobotModel::joint_index(const std::string& name) const {
  const auto it = joint_by_name_.find(name);
  return it == joint_by_name_.end() ? -1 : it->second;
}

std::size_t RobotModel::sphere_count() const {
  std::size_t n = 0;
  for (const auto& s : spheres_) n += s.size();
  return n;
}

std::vector<double> RobotModel::joint_positions(const std::map<std::string, double>& values,
                                                std::vector<std::string>* report) const {
  // The message is built only when there is a report to take it: forward kinematics runs per frame and
  // per IK step without one.
  const auto note = [&](const auto& make_text) {
    if (report) report->push_back(make_text());
  };
  if (report) {  // only a report needs these
    for (const auto& entry : values) {  // a named pair: clang 14 cannot capture a structured binding
      const std::string& name = entry.first;
      const int j = joint_index(name);
      if (j < 0)
        note([&] { return "unknown joint '" + name + "' ignored"; });
      else if (joints_[static_cast<std::size_t>(j)].type == JointType::kFixed)
        note([&] { return "joint '" + name + "' is fixed; its value is ignored"; });
    }
  }
  std::vector<double> position(joints_.size(), 0.0);
  for (std::size_t index = 0; index < joints_.size(); ++index) {
    const RobotJoint& joint = joints_[index];
    double q = 0.0;
    if (joint.type != JointType::kFixed && joint.mimic_of < 0) {
      const auto it = values.find(joint.name);
      if (it == values.end()) {
        note([&] { return "joint '" + joint.name + "' missing; using its default"; });
      } else if (!std::isfinite(it->second)) {
        note([&] { return "joint '" + joint.name + "' is not finite; using its default"; });
      } else {
        q = it->second;
      }
      if (joint.limited && (q < joint.lower || q > joint.upper)) {
        if (it != values.end() && std::isfinite(it->second))
          note([&] { return "joint '" + joint.name + "' clamped to its limits"; });
        q = std::clamp(q, joint.lower, joint.upper);
      }
    }
    position[index] = q;
  }
  for (const int follower : mimic_order_) {  // each after its leader
    const RobotJoint& joint = joints_[static_cast<std::size_t>(follower)];
    double q = joint.mimic_multiplier * position[static_cast<std::size_t>(joint.mimic_of)] + joint.mimic_offset;
    if (joint.limited) q = std::clamp(q, joint.lower, joint.upper);
    // A log that also gives the follower's value (a gripper's JointState lists both fingers): the
    // URDF's rule wins; only a value that disagrees with it is worth a word.
    if (const auto it = values.find(joint.name); it != values.end() && !(std::abs(it->second - q) <= 1e-9))
      note([&] {
        return "joint '" + joint.name + "' mimics '" + joints_[static_cast<std::size_t>(joint.mimic_of)].name +
               "': its value is taken from that joint, not from the log";
      });
    position[static_cast<std::size_t>(follower)] = q;
  }
  return position;
}

/// The motion a joint at q adds to its origin: a rotation about its axis, or a shift along it.
static Eigen::Isometry3d joint_motion(const RobotJoint& joint, double q) {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  if (joint.type == JointType::kRevolute || joint.type == JointType::kContinuous) {
    motion.rotate(Eigen::AngleAxisd(q, joint.axis));
  } else if (joint.type == JointType::kPrismatic) {
    motion.translate(q * joint.axis);
  }
  return motion;
}

LinkPoses RobotModel::forward_kinematics(const std::map<std::string, double>& values,
                                         std::vector<std::string>* report) const {
  const std::vector<double> position = joint_positions(values, report);
  LinkPoses poses(links_.size(), Eigen::Isometry3d::Identity());
  for (std::size_t index = 0; index < joints_.size(); ++index) {  // parents first
    const RobotJoint& joint = joints_[index];
    poses[static_cast<std::size_t>(joint.child_link)] =
        poses[static_cast<std::size_t>(joint.parent_link)] * joint.origin * joint_motion(joint, position[index]);
  }
  return poses;
}

Eigen::Isometry3d RobotModel::link_pose(const std::map<std::string, double>& values, int link) const {
  if (link < 0 || static_cast<std::size_t>(link) >= links_.size())
    throw ModelError(source_ + ": no link " + std::to_string(link));
  const std::vector<double> position = joint_positions(values, nullptr);
  std::vector<int> path;  // the joints from `link` up to the root
  for (int j = links_[static_cast<std::size_t>(link)].parent_joint; j >= 0;
       j = links_[static_cast<std::size_t>(joints_[static_cast<std::size_t>(j)].parent_link)].parent_joint)
    path.push_back(j);
  // The products forward_kinematics forms, root first, so the pose is the same to the bit.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const RobotJoint& joint = joints_[static_cast<std::size_t>(*it)];
    pose = pose * joint.origin * joint_motion(joint, position[static_cast<std::size_t>(*it)]);
  }
  return pose;
}

void RobotModel::spheres_in_root(const LinkPoses& poses, const std::vector<std::string>& names,
                                 SphereCloud& out) const {
  std::vector<int> chosen;
  if (names.empty()) {
    for (std::size_t i = 0; i < links_.size(); ++i) chosen.push_back(static_cast<int>(i));
  }
  for (const std::string& name : names) {
    const int i = link_index(name);
    if (i < 0) throw ModelError(source_ + ": no link '" + name + "'");
    chosen.push_back(i);
  }
  for (const int i : chosen) {
    const Eigen::Isometry3d& pose = poses.at(static_cast<std::size_t>(i));
    for (const LinkSphere& s : spheres_[static_cast<std::size_t>(i)]) {
      const Eigen::Vector3d c = pose * s.center_m;
      out.cx.push_back(c.x()), out.cy.push_back(c.y()), out.cz.push_back(c.z()), out.r.push_back(s.radius_m);
      out.link.push_back(i);
    }
  }
}

void RobotModel::set_spheres(int link, std::vector<LinkSphere> spheres) {
  if (link < 0 || static_cast<std::size_t>(link) >= spheres_.size())
    throw ModelError("set_spheres: no link " + std::to_string(link) + " (the robot has " +
                     std::to_string(spheres_.size()) + ")");
  for (const LinkSphere& s : spheres)
    if (!(s.center_m.allFinite() && std::isfinite(s.radius_m) && s.radius_m > 0))
      throw ModelError("set_spheres: link '" + links_[static_cast<std::size_t>(link)].name +
                       "': a sphere is not finite or has radius <= 0");
  spheres_[static_cast<std::size_t>(link)] = std::move(spheres);
}

}  // namespace contactfuse
