#include "io/sensor_log.hpp"

#include <cmath>
#include <algorithm>
#include <charconv>
#include <cstring>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <fstream>
#include <sstream>
#include <vector>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "util/enum_table.hpp"
#include "util/pcl_console.hpp"
#include "util/file_reading.hpp"
#include "io/cfl_value.hpp"
#include "io/json_fields.hpp"
#include "io/sensor_checks.hpp"

namespace contactfuse {
namespace {

using namespace json_fields;

// {"boxes": [{"min": [x, y, z]}]} (a scene record) is the deepest a record goes.
constexpr int kMaxDepth = 4;

std::string resolve(const std::string& path, const std::string& base_dir) {
  const std::filesystem::path p(path);  // pure path arithmetic: nothing here touches the disk
  return p.is_absolute() || base_dir.empty() ? path : (std::filesystem::path(base_dir) / p).string();
}

Eigen::Vector3d vector3(const json& value, const char* field) {
  if (!value.is_array() || value.size() != 3)
    throw InputError(std::string(field) + " must be an array of 3 numbers, got " + describe(value));
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
    v[i] = number(value[static_cast<std::size_t>(i)], std::string(field) + "[" + std::to_string(i) + "]");
  return v;
}

void parse_joints(const json& r, SensorRecord& out) {
  reject_unknown_fields(r, {"t", "type", "positions"}, "joints");
  const json& positions = require(r, "positions", "joints");
  if (!positions.is_object())
    throw InputError(std::string("positions must be an object of joint name: value, got ") + positions.type_name());
  for (const auto& item : positions.items()) {
    const double value = number(item.value(), "positions[" + json_quoted(item.key()) + "]");
    sensor_checks::check_joint("positions", item.key(), value);
    out.joints[item.key()] = value;
  }
}

void parse_hand(const json& r, SensorRecord& out) {
  reject_unknown_fields(r, {"t", "type", "commanded", "actuated"}, "hand");
  for (const char* field : {"commanded", "actuated"}) {
    const auto it = r.find(field);
    if (it == r.end()) continue;
    if (!it->is_boolean()) throw InputError(std::string(field) + " must be true or false, got " + describe(*it));
    (std::string(field) == "commanded" ? out.commanded : out.actuated) = it->get<bool>();
  }
  if (!out.commanded && !out.actuated) throw InputError("a hand record needs 'commanded' or 'actuated'");
}

void parse_wrench(const json& r, SensorRecord& out) {
  reject_unknown_fields(r, {"t", "type", "wrench"}, "wrench");
  const json& w = require(r, "wrench", "wrench");
  if (!w.is_array() || w.size() != 6) throw InputError("wrench must be [fx, fy, fz, tx, ty, tz], got " + describe(w));
  double v[6];
  for (std::size_t i = 0; i < 6; ++i) {
    v[i] = number(w[i], "wrench[" + std::to_string(i) + "]");
    sensor_checks::check_wrench_component(i, v[i]);
  }
  out.wrench.force_n = {v[0], v[1], v[2]};
  out.wrench.torque_nm = {v[3], v[4], v[5]};
}

void parse_tactile(const json& r, const SensorModel& sensors, SensorRecord& out) {
  reject_unknown_fields(r, {"t", "type", "pad", "rows", "cols", "values"}, "tactile");
  out.tactile.pad = text(require(r, "pad", "tactile"), "pad");
  const TactilePad* pad = &sensor_checks::tactile_pad(sensors, out.tactile.pad);
  const double rows = number(require(r, "rows", "tactile"), "rows"),
               cols = number(require(r, "cols", "tactile"), "cols");
  if (rows != pad->rows || cols != pad->cols)
    throw InputError("pad " + json_quoted(pad->id) + " is " + std::to_string(pad->rows) + " x " +
                     std::to_string(pad->cols) + " taxels, the record says " + format_number(rows) + " x " +
                     format_number(cols));
  const json& values = require(r, "values", "tactile");
  const std::size_t n = sensor_checks::taxel_count(*pad);
  if (!values.is_array() || values.size() != n)
    throw InputError("values must be an array of rows x cols = " + std::to_string(n) + " numbers, got " +
                     describe(values));
  out.tactile.values.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = number(values[i], "values[" + std::to_string(i) + "]");
    sensor_checks::check_taxel(i, v);
    out.tactile.values[i] = v;
  }
}

/// A whole unsigned number, or nothing: "abc", "-1" and "12x" are not numbers of a header.
std::optional<std::uint64_t> whole(const std::string& word) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
  if (r.ec != std::errc() || r.ptr != word.data() + word.size()) return std::nullopt;
  return v;
}

/// The header fields the checks need, as the lines up to DATA give them (nothing checked yet).
struct PcdHeader {
  std::vector<std::string> fields, types;
  std::vector<std::uint64_t> sizes, counts;
  std::optional<std::uint64_t> width, height, points;
  std::string data;  // the DATA kind; empty until the DATA line is read
};

/// The error for a pcd file that fails a header check.
InputError pcd_error(const std::string& path, const std::string& why) {
  return InputError("pcd file '" + path + "': " + why);
}

/// Appends the whole numbers of a SIZE or COUNT line to `out`.
void append_whole_numbers(const std::string& path, const std::string& key, const std::vector<std::string>& words,
                          std::vector<std::uint64_t>& out) {
  for (const std::string& w : words) {
    const auto v = whole(w);
    if (!v) throw pcd_error(path, key + " must list whole numbers, got '" + w.substr(0, 20) + "'");
    out.push_back(*v);
  }
}

/// The one whole number of a WIDTH, HEIGHT or POINTS line.
std::uint64_t one_whole_number(const std::string& path, const std::string& key, const std::vector<std::string>& words) {
  const std::optional<std::uint64_t> v = words.size() == 1 ? whole(words[0]) : std::nullopt;
  if (!v) throw pcd_error(path, key + " must be one whole number");
  return *v;
}

/// Records header line `n` (from 0, comments counted) in `header`; refuses a line that is no PCD header line.
void parse_pcd_header_line(const std::string& path, const std::string& line, int n, PcdHeader& header) {
  std::istringstream words(line);
  std::string key, word;
  words >> key;
  std::vector<std::string> rest;
  while (words >> word) rest.push_back(word);
  if (key == "FIELDS") {
    header.fields = rest;
  } else if (key == "TYPE") {
    header.types = rest;
  } else if (key == "SIZE") {
    append_whole_numbers(path, key, rest, header.sizes);
  } else if (key == "COUNT") {
    append_whole_numbers(path, key, rest, header.counts);
  } else if (key == "WIDTH") {
    header.width = one_whole_number(path, key, rest);
  } else if (key == "HEIGHT") {
    header.height = one_whole_number(path, key, rest);
  } else if (key == "POINTS") {
    header.points = one_whole_number(path, key, rest);
  } else if (key == "DATA") {
    header.data = rest.empty() ? "?" : rest[0];
  } else if (key != "VERSION" && key != "VIEWPOINT") {
    // Nothing of the file is quoted: a path that names some other file (../../etc/passwd) must not
    // have its contents copied into our messages.
    throw pcd_error(path, n == 0 || (header.fields.empty() && header.types.empty() && !header.width)
                              ? std::string("not a PCD file: its first line is not a PCD header line")
                              : "line " + std::to_string(n + 1) + " of the header is not a PCD header line");
  }
}

/// Reads the header lines up to and including DATA (at most 64), leaving `in` at the start of the data.
PcdHeader read_pcd_header_lines(std::istream& in, const std::string& path) {
  PcdHeader header;
  std::string line;
  for (int n = 0; n < 64 && header.data.empty(); ++n) {
    if (!std::getline(in, line)) throw pcd_error(path, "the header ends before its DATA line");
    if (line.empty() || line[0] == '#') continue;
    parse_pcd_header_line(path, line, n, header);
  }
  if (header.data.empty()) throw pcd_error(path, "no DATA line in the first 64 header lines");
  return header;
}

/// Checks FIELDS, SIZE, TYPE and COUNT agree and hold sizes PCL reads; returns the bytes of one point.
std::uint64_t check_pcd_fields(const PcdHeader& header, const std::string& path) {
  const std::vector<std::string>& fields = header.fields;
  const std::vector<std::uint64_t>& sizes = header.sizes;
  const std::vector<std::uint64_t>& counts = header.counts;
  if (sizes.size() != fields.size() || header.types.size() != fields.size() || counts.size() != fields.size())
    throw pcd_error(path, "FIELDS, SIZE, TYPE and COUNT list different numbers of entries");
  std::uint64_t point_bytes = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (sizes[i] != 1 && sizes[i] != 2 && sizes[i] != 4 && sizes[i] != 8)
      throw pcd_error(path, "SIZE of '" + fields[i] + "' must be 1, 2, 4 or 8");
    if (counts[i] == 0 || counts[i] > 4096) throw pcd_error(path, "COUNT of '" + fields[i] + "' must be in [1, 4096]");
    point_bytes += sizes[i] * counts[i];
  }
  return point_bytes;
}

/// Checks the header has x, y and z fields of the one layout PCL's PointXYZ reads (float32).
void check_pcd_xyz_fields(const PcdHeader& header, const std::string& path) {
  for (const char* axis : {"x", "y", "z"}) {
    const auto it = std::find(header.fields.begin(), header.fields.end(), axis);
    if (it == header.fields.end()) throw pcd_error(path, std::string("no '") + axis + "' field");
    const auto i = static_cast<std::size_t>(it - header.fields.begin());
    // PCL would read any other type into a float x, y, z as 0 without a word.
    if (header.types[i] != "F" || header.sizes[i] != 4 || header.counts[i] != 1)
      throw pcd_error(path, std::string("field '") + axis +
                                "' must be TYPE F, SIZE 4, COUNT 1 (float32), as PCL's PointXYZ reads it");
  }
}

/// Checks WIDTH, HEIGHT and POINTS agree and bound the allocation; returns the number of points.
std::uint64_t check_pcd_point_count(const PcdHeader& header, const std::string& path) {
  constexpr std::uint64_t kMaxPoints = std::uint64_t{1} << 28;  // 268 M points: far beyond any depth image
  if (!header.width) throw pcd_error(path, "no WIDTH");
  const std::uint64_t width = *header.width, height = header.height.value_or(1);  // no HEIGHT: one row
  if (width > kMaxPoints || height > kMaxPoints || width * height > kMaxPoints)
    throw pcd_error(path, "more than 2^28 points");
  const std::uint64_t points = header.points.value_or(width * height);
  if (points != width * height) throw pcd_error(path, "POINTS is not WIDTH x HEIGHT");
  return points;
}

/// Refuses data with a line that starts with a header keyword, then puts `in` back at the data's start.
void reject_header_keywords_in_data(std::istream& in, std::uint64_t header_bytes, const std::string& path) {
  // PCL 1.13 goes on parsing header lines after DATA: a line of the data that starts with a header
  // keyword (COLUMNS, WIDTH, ...) is taken as one, and crashes it (found by tests/fuzz, fuzz_pcd).
  // Refused here, naming nothing of the file; ascii data are numbers and never look like that. The
  // data is scanned in blocks (a binary body may hold no line break at all); PCL matches a keyword
  // only at the start of a line.
  static constexpr const char* kKeywords[] = {"VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
                                              "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  constexpr std::size_t kCarry = 16;  // longer than any keyword
  std::vector<char> block(std::size_t{1} << 20);
  std::string window = "\n";  // the data starts a line
  std::uint64_t window_at = header_bytes - 1;  // file offset of window[0]
  for (;;) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    window.append(block.data(), got);
    const std::size_t scan_end = in ? window.size() - std::min(window.size(), kCarry) : window.size();
    for (std::size_t i = window.find('\n'); i != std::string::npos && i < scan_end; i = window.find('\n', i + 1))
      for (const char* k : kKeywords)
        if (window.compare(i + 1, std::strlen(k), k) == 0)
          throw pcd_error(path, "byte " + std::to_string(window_at + i + 1) +
                                    " of the file starts a data line with the header keyword " + k +
                                    ", which PCL would read as a header line; the file is refused");
    const std::size_t keep = std::min(window.size(), kCarry);
    window_at += window.size() - keep;
    window.erase(0, window.size() - keep);
    if (!in) break;
  }
  in.clear();
  in.seekg(static_cast<std::streamoff>(header_bytes));
}

/// Checks the data after the header is long enough for the points in its DATA kind.
void check_pcd_body_size(const std::string& data, std::uint64_t points, std::uint64_t point_bytes,
                         std::uint64_t body_bytes, const std::string& path) {
  // Binary data holds every point; ascii needs at least "x y z\n" a point; compressed data starts with
  // its two sizes, checked in check_pcd_compressed_sizes.
  const std::uint64_t need_bytes = data == "binary"  ? points * point_bytes
                                   : data == "ascii" ? points * 6
                                   : points > 0      ? 8
                                                     : 0;
  if (body_bytes < need_bytes)
    throw pcd_error(path, "the file is too short for its " + std::to_string(points) + " points (truncated?)");
}

/// Checks the two size words that start compressed data (read from `in`) against the file and the header.
void check_pcd_compressed_sizes(std::istream& in, std::uint64_t points, std::uint64_t point_bytes,
                                std::uint64_t body_bytes, const std::string& path) {
  // PCL trusts the two 4-byte words after the header (compressed size, then uncompressed size, in the
  // host's byte order as PCL writes them): it resizes its buffer to the second (4 GB from a 1 KB file)
  // and maps the first many bytes, past the end of a short file.
  std::uint32_t size_words[2] = {0, 0};
  if (!in.read(reinterpret_cast<char*>(size_words), sizeof size_words))
    throw pcd_error(path, "cannot read the compressed data's sizes");
  const std::uint64_t packed_bytes = size_words[0], unpacked_bytes = size_words[1];
  // check_pcd_body_size saw to body_bytes >= 8.
  if (packed_bytes > body_bytes - 8)
    throw pcd_error(path, "the compressed data is " + std::to_string(packed_bytes) + " bytes, more than the " +
                              std::to_string(body_bytes - 8) + " the file holds (truncated?)");
  if (unpacked_bytes != points * point_bytes)
    throw pcd_error(path, "the compressed data unpacks to " + std::to_string(unpacked_bytes) + " bytes, not the " +
                              std::to_string(points) + " points x " + std::to_string(point_bytes) +
                              " bytes the header declares");
  // LZF's densest code is a 3-byte back reference copying 264 bytes: no stream expands more than 88 times.
  if (unpacked_bytes > packed_bytes * 88)
    throw pcd_error(path, std::to_string(packed_bytes) + " bytes of LZF data cannot unpack to " +
                              std::to_string(unpacked_bytes) + " bytes");
}

/// Checks a PCD header before PCL reads the file: Debian's PCL 1.13 dereferences garbage on a file
/// without a valid header, reads fields it cannot convert as zeros, and allocates whatever the header
/// claims. Returns the number of points the header declares.
std::size_t check_pcd_header(const std::string& path, std::uintmax_t file_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("pcd file '" + path + "' cannot be opened");
  PcdHeader header = read_pcd_header_lines(in, path);
  if (header.data != "ascii" && header.data != "binary" && header.data != "binary_compressed")
    throw pcd_error(path, "DATA must be ascii, binary or binary_compressed");
  if (header.counts.empty()) header.counts.assign(header.fields.size(), 1);  // no COUNT line: one of each field
  const std::uint64_t point_bytes = check_pcd_fields(header, path);
  check_pcd_xyz_fields(header, path);
  const std::uint64_t points = check_pcd_point_count(header, path);

  const auto header_bytes = static_cast<std::uint64_t>(std::max<std::streamoff>(in.tellg(), 0));
  reject_header_keywords_in_data(in, header_bytes, path);  // leaves `in` back at the data's start
  const std::uint64_t body_bytes = file_bytes > header_bytes ? file_bytes - header_bytes : 0;
  check_pcd_body_size(header.data, points, point_bytes, body_bytes, path);
  if (header.data == "binary_compressed" && points > 0)
    check_pcd_compressed_sizes(in, points, point_bytes, body_bytes, path);
  return static_cast<std::size_t>(points);
}

/// Reads x, y, z; points without depth (NaN or infinite, as an organised cloud marks them) are dropped
/// and counted in `dropped`.
void read_pcd(const std::string& path, PointCloudSoA& out, std::size_t& dropped) {
  // The size bound is the header's (check_pcd_header): points, fields and, compressed, the size words.
  const std::uintmax_t bytes =
      regular_file_size<InputError>(path, std::numeric_limits<std::uintmax_t>::max(), "pcd file");
  if (check_pcd_header(path, bytes) == 0) return;  // an empty view: nothing for PCL to read
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::PCDReader reader;  // returns < 0 on failure
  silence_pcl_console();  // the reasons are ours (check_pcd_header), not PCL's bare lines
  if (reader.read(path, cloud) < 0) throw InputError("pcd file '" + path + "' cannot be read as x, y, z points");
  out.x.reserve(cloud.size()), out.y.reserve(cloud.size()), out.z.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const pcl::PointXYZ& p = cloud.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      ++dropped;  // no depth at this pixel: not a point
      continue;
    }
    out.x.push_back(p.x), out.y.push_back(p.y), out.z.push_back(p.z);
  }
}

void parse_points(const json& r, const std::string& base_dir, SensorRecord& out) {
  reject_unknown_fields(r, {"t", "type", "frame", "points", "pcd"}, "points");
  if (const auto it = r.find("frame"); it != r.end()) {
    const std::string frame = text(*it, "frame");
    if (frame != "camera" && frame != "root")
      throw InputError("frame must be \"camera\" or \"root\", got " + describe(*it));
    out.points_in_camera_frame = frame == "camera";
  }
  const auto inline_points = r.find("points"), file = r.find("pcd");
  if ((inline_points == r.end()) == (file == r.end()))
    throw InputError("a points record needs exactly one of 'points' and 'pcd'");
  if (inline_points != r.end())
    triples(*inline_points, "points", out.points.x, out.points.y, out.points.z);
  else
    read_pcd(resolve(text(*file, "pcd"), base_dir), out.points, out.dropped_points);
}

void parse_object_pose(const json& r, const std::string& base_dir, SensorRecord& out) {
  reject_unknown_fields(r, {"t", "type", "mesh", "position", "orientation"}, "object_pose");
  if (const auto it = r.find("mesh"); it != r.end()) out.object.mesh_path = resolve(text(*it, "mesh"), base_dir);
  const Eigen::Vector3d position = vector3(require(r, "position", "object_pose"), "position");
  const json& q = require(r, "orientation", "object_pose");
  if (!q.is_array() || q.size() != 4)
    throw InputError("orientation must be a quaternion [qx, qy, qz, qw], got " + describe(q));
  Eigen::Quaterniond rotation;
  rotation.x() = number(q[0], "orientation[0]"), rotation.y() = number(q[1], "orientation[1]");
  rotation.z() = number(q[2], "orientation[2]"), rotation.w() = number(q[3], "orientation[3]");
  out.object.pose = Eigen::Isometry3d::Identity();
  out.object.pose.linear() = sensor_checks::rotation_of(rotation);
  out.object.pose.translation() = position;
}

void parse_scene(const json& r, SensorRecord& out) {
  reject_unknown_fields(r, {"t", "type", "table", "table_height_m", "table_half_size_m", "boxes"}, "scene");
  if (const auto it = r.find("table"); it != r.end()) {
    if (!it->is_boolean()) throw InputError("table must be true or false, got " + describe(*it));
    out.scene.table = it->get<bool>();
  }
  if (const auto it = r.find("table_height_m"); it != r.end()) out.scene.table_height_m = number(*it, "table_height_m");
  if (const auto it = r.find("table_half_size_m"); it != r.end()) {
    const double half = number(*it, "table_half_size_m");
    if (!(half > 0)) throw InputError("table_half_size_m must be > 0, got " + format_number(half));
    out.scene.table_half_size_m = half;
  }
  if (const auto it = r.find("boxes"); it != r.end()) {
    if (!it->is_array())
      throw InputError("boxes must be an array of {\"min\": [x, y, z], \"max\": [x, y, z]}, got " + describe(*it));
    std::vector<NullBox> boxes;
    for (std::size_t i = 0; i < it->size(); ++i) {
      const json& b = (*it)[i];
      const std::string name = "boxes[" + std::to_string(i) + "]";
      if (!b.is_object())
        throw InputError(name + " must be an object {\"min\": [x, y, z], \"max\": [x, y, z]}, got " + describe(b));
      reject_unknown_fields(b, {"min", "max"}, "scene box");
      NullBox box;
      box.min_m = vector3(require(b, "min", "scene box"), (name + ".min").c_str());
      box.max_m = vector3(require(b, "max", "scene box"), (name + ".max").c_str());
      if ((box.max_m.array() <= box.min_m.array()).any()) throw InputError(name + " needs min < max on every axis");
      boxes.push_back(box);
    }
    out.scene.boxes = std::move(boxes);
  }
}

}  // namespace

constexpr EnumName<SensorRecord::Kind> kKindNames[] = {
    {SensorRecord::Kind::kJoints, "joints"}, {SensorRecord::Kind::kHand, "hand"},
    {SensorRecord::Kind::kWrench, "wrench"}, {SensorRecord::Kind::kTactile, "tactile"},
    {SensorRecord::Kind::kPoints, "points"}, {SensorRecord::Kind::kObjectPose, "object_pose"},
    {SensorRecord::Kind::kScene, "scene"}};

const char* to_string(SensorRecord::Kind kind) { return name_of(kKindNames, kind); }

namespace {

void parse_sensor_value(const json& r, const SensorModel& sensors, const std::string& base_dir, SensorRecord& out) {
  if (!r.is_object()) throw InputError(std::string("record must be a JSON object, got ") + r.type_name());
  out = SensorRecord{};
  out.t_s = number(require(r, "t", "sensor"), "t");
  const std::string type = text(require(r, "type", "sensor"), "type");
  if (!value_of(kKindNames, type, out.kind))
    throw InputError("type must be " + names_of(kKindNames) + ", got " + json_quoted(type));
  switch (out.kind) {
    case SensorRecord::Kind::kJoints: return parse_joints(r, out);
    case SensorRecord::Kind::kHand: return parse_hand(r, out);
    case SensorRecord::Kind::kWrench: return parse_wrench(r, out);
    case SensorRecord::Kind::kTactile: return parse_tactile(r, sensors, out);
    case SensorRecord::Kind::kPoints: return parse_points(r, base_dir, out);
    case SensorRecord::Kind::kObjectPose: return parse_object_pose(r, base_dir, out);
    case SensorRecord::Kind::kScene: return parse_scene(r, out);
  }
}

}  // namespace

void parse_sensor_record(std::string_view line, const SensorModel& sensors, const std::string& base_dir,
                         SensorRecord& out) {
  parse_sensor_value(parse_record(line, kMaxDepth, "a scene record's {\"boxes\": [{\"min\": [x, y, z]}]}"), sensors,
                     base_dir, out);
}

void parse_sensor_chunk(std::span<const std::byte> payload, const SensorModel& sensors, const std::string& base_dir,
                        SensorRecord& out) {
  parse_sensor_value(cfl::decode_value_tree(payload, kMaxDepth), sensors, base_dir, out);
}

void sensor_record_to_value_tree(std::string_view line, std::string& payload) {
  cfl::encode_value_tree(line, kMaxDepth, payload);
}

void sensor_value_tree_to_json(std::span<const std::byte> payload, std::string& line) {
  const json value = cfl::decode_value_tree(payload, kMaxDepth);
  if (!value.is_object()) throw InputError(std::string("record must be a JSON object, got ") + value.type_name());
  line = value.dump();
}

RecordFamily guess_record_family(std::string_view line) {
  const json r = parse_record(line, kMaxDepth, "the format");  // a malformed record: its own reason
  if (r.contains("source") || r.contains("sources")) return RecordFamily::kFuse;
  if (r.contains("type")) return RecordFamily::kSensor;
  return RecordFamily::kUnknown;
}

}  // namespace contactfuse
