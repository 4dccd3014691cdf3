// The sensor log records (src/io/sensor_log.hpp): every type parsed, every bad input named.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "io/sensor_log.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

SensorRecord parse(const std::string& line, const std::string& base = "") {
  static const RobotDescription m = load_robot_description(kRobot);
  SensorRecord r;
  parse_sensor_record(line, m.sensors, base, r);
  return r;
}

std::string error_of(const std::string& line, const std::string& base = "") {
  try {
    parse(line, base);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string taxels(int n, const std::string& value = "0") {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? "," : "") + value;
  return s + "]";
}

TEST(SensorLog, ParsesEveryRecordType) {
  SensorRecord j =
      parse(R"({"t": 0.1, "type": "joints", "positions": {"arm_joint_1": 0.3, "finger_1_distal_joint": -0.5}})");
  EXPECT_EQ(j.kind, SensorRecord::Kind::kJoints);
  EXPECT_DOUBLE_EQ(j.t_s, 0.1);
  EXPECT_DOUBLE_EQ(j.joints.at("arm_joint_1"), 0.3);
  EXPECT_DOUBLE_EQ(j.joints.at("finger_1_distal_joint"), -0.5);

  SensorRecord h = parse(R"({"t": 0, "type": "hand", "actuated": true})");
  EXPECT_FALSE(h.commanded.has_value());
  EXPECT_EQ(h.actuated, std::optional<bool>(true));

  SensorRecord w = parse(R"({"t": 0, "type": "wrench", "wrench": [1, 2, 3, 4, 5, 6]})");
  EXPECT_EQ(w.wrench.force_n, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(w.wrench.torque_nm, Eigen::Vector3d(4, 5, 6));

  SensorRecord t = parse(R"({"t": 0, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": )" +
                         taxels(24, "0.5") + "}");
  EXPECT_EQ(t.tactile.pad, "finger_1_tip");
  EXPECT_EQ(t.tactile.values.size(), 24u);

  SensorRecord p = parse(R"({"t": 0, "type": "points", "frame": "root", "points": [[1, 2, 3], [4, 5, 6]]})");
  EXPECT_FALSE(p.points_in_camera_frame);
  ASSERT_EQ(p.points.size(), 2u);
  EXPECT_DOUBLE_EQ(p.points.z[1], 6.0);
  EXPECT_TRUE(parse(R"({"t": 0, "type": "points", "points": []})").points_in_camera_frame) << "camera is the default";

  SensorRecord o = parse(
      R"({"t": 0, "type": "object_pose", "mesh": "objects/box.obj", "position": [1, 2, 3], "orientation": [0, 0, 0.7071, 0.7071]})",
      "/logs");
  EXPECT_EQ(o.object.mesh_path, "/logs/objects/box.obj") << "relative to the log's folder";
  EXPECT_TRUE(o.object.pose.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((o.object.pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6))
      << "a quarter turn about z, normalised";
}

TEST(SensorLog, ASceneRecordGivesOnlyTheFieldsItHasAndNamesEachBadOne) {
  const SensorRecord all = parse(
      R"({"t": 0, "type": "scene", "table": false, "table_height_m": 0.72, "table_half_size_m": 1.5, "boxes": [{"min": [0.5, -0.4, 0.72], "max": [0.6, 0.4, 1.1]}]})");
  EXPECT_EQ(all.kind, SensorRecord::Kind::kScene);
  ASSERT_TRUE(all.scene.table && all.scene.table_height_m && all.scene.table_half_size_m && all.scene.boxes);
  EXPECT_FALSE(*all.scene.table);
  EXPECT_EQ(*all.scene.table_height_m, 0.72);
  EXPECT_EQ(*all.scene.table_half_size_m, 1.5);
  ASSERT_EQ(all.scene.boxes->size(), 1u);
  EXPECT_EQ((*all.scene.boxes)[0].min_m, Eigen::Vector3d(0.5, -0.4, 0.72));
  EXPECT_EQ((*all.scene.boxes)[0].max_m, Eigen::Vector3d(0.6, 0.4, 1.1));
  const SensorRecord height = parse(R"({"t": 0, "type": "scene", "table_height_m": -0.1})");
  EXPECT_FALSE(height.scene.table || height.scene.table_half_size_m || height.scene.boxes)
      << "a field left out keeps the config's";
  EXPECT_EQ(*height.scene.table_height_m, -0.1);
  const SensorRecord none = parse(R"({"t": 0, "type": "scene", "boxes": []})");
  ASSERT_TRUE(none.scene.boxes);
  EXPECT_TRUE(none.scene.boxes->empty()) << "an empty list clears the config's boxes";
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "table": 1})").find("table must be true or false"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "table_height_m": "high"})").find("table_height_m"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "table_half_size_m": 0})").find("table_half_size_m must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "table_heigth_m": 0})").find("table_heigth_m"), std::string::npos)
      << "a misspelt field";
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "boxes": {"min": [0, 0, 0]}})").find("boxes must be an array"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "boxes": [{"min": [0, 0, 0]}]})").find("max"), std::string::npos);
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "boxes": [{"min": [0, 0, 0], "max": [1, 0, 1]}]})")
                .find("boxes[0] needs min < max"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "boxes": [{"min": [0, 0, 0], "max": [1, 1, "high"]}]})")
                .find("boxes[0].max"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"t": 0, "type": "scene", "boxes": [{"min": [0, 0, 0], "max": [1, 1, 1], "colour": 1}]})")
                .find("colour"),
            std::string::npos);
}

TEST(SensorLog, ReadsPcdFilesWithPcl) {
  const auto dir = std::filesystem::temp_directory_path() / "contactfuse_sensor_log_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "view.pcd")
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0.5 0.25 1\n-1 2 3.5\n";
  const SensorRecord r = parse(R"({"t": 0, "type": "points", "pcd": "view.pcd"})", dir.string());
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_DOUBLE_EQ(r.points.x[0], 0.5);
  EXPECT_DOUBLE_EQ(r.points.y[0], 0.25);
  EXPECT_DOUBLE_EQ(r.points.z[1], 3.5);
  EXPECT_EQ(r.dropped_points, 0u);
  // An organised cloud (WIDTH x HEIGHT pixels) marks pixels without depth with NaN: they are dropped
  // and counted, and the record stands.
  std::ofstream(dir / "organised.pcd")
      << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA ascii\n0.5 0.25 1\nnan nan nan\n-1 2 3.5\nnan nan nan\n";
  const SensorRecord organised = parse(R"({"t": 0, "type": "points", "pcd": "organised.pcd"})", dir.string());
  ASSERT_EQ(organised.points.size(), 2u);
  EXPECT_EQ(organised.dropped_points, 2u);
  EXPECT_DOUBLE_EQ(organised.points.x[1], -1.0);
  EXPECT_NE(error_of(R"({"t": 0, "type": "points", "pcd": "missing.pcd"})", dir.string())
                .find("missing.pcd': it does not exist or is not a regular file"),
            std::string::npos);
  // A name the file system refuses (too long) is a bad record too, not an exception out of the stream.
  EXPECT_NE(error_of(R"({"t": 0, "type": "points", "pcd": ")" + std::string(300, 'a') + R"(.pcd"})", dir.string())
                .find("does not exist"),
            std::string::npos);
  // Files PCL itself would crash on, or read past the end of, are refused with the reason.
  const std::string header =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\n";
  const std::pair<std::string, std::string> broken[] = {
      {"this is not a point cloud\n", "not a PCD file: its first line is not a PCD header line"},
      {"root:x:0:0:root:/root:/bin/bash\n", "not a PCD file"},
      {"VERSION 0.7\nFIELDS x y z\n", "the header ends before its DATA line"},
      {"VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n", "no 'z' field"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n", "different numbers"},
      {header + "DATA binary\n" + std::string(20, '\0'), "too short for its 3 points"},
      {header + "DATA jpeg\n", "DATA must be"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "must be TYPE F, SIZE 4"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE I I I\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "must be TYPE F, SIZE 4"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967296\nHEIGHT 4294967296\nPOINTS 0\nDATA ascii\n",
       "more than 2^28 points"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH abc\nDATA ascii\n", "WIDTH must be one whole number"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 0\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n", "SIZE of 'z' must be"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000\nDATA ascii\n1 2 3\n",
       "too short for its 1000 points"},
  };
  for (const auto& [text, reason] : broken) {
    std::ofstream(dir / "broken.pcd", std::ios::binary) << text;
    const std::string e = error_of(R"({"t": 0, "type": "points", "pcd": "broken.pcd"})", dir.string());
    EXPECT_NE(e.find(reason), std::string::npos) << e;
    EXPECT_EQ(e.find("bash"), std::string::npos) << "the message quotes a file that is not a PCD: " << e;
  }
  std::filesystem::remove_all(dir);
}

/// A binary_compressed PCD: the header, the two size words PCL reads (host order), then the LZF data.
std::string compressed_pcd(std::uint64_t points, std::uint32_t packed, std::uint32_t unpacked, const std::string& lzf) {
  std::string text = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + std::to_string(points) +
                     "\nHEIGHT 1\nPOINTS " + std::to_string(points) + "\nDATA binary_compressed\n";
  text.append(reinterpret_cast<const char*>(&packed), 4).append(reinterpret_cast<const char*>(&unpacked), 4);
  return text + lzf;
}

// Found by fuzz_pcd (tests/fuzz): PCL 1.13 parses a data line that starts with a header keyword as a
// header line and crashes. Such a file is refused before PCL sees it, at the byte where the line starts.
TEST(SensorLog, APcdWhoseDataLooksLikeAHeaderLineIsRefusedBeforePcl) {
  const auto dir = std::filesystem::temp_directory_path() / "contactfuse_sensor_log_keyword";
  std::filesystem::create_directories(dir);
  const std::string header =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary\n";
  const auto error_for = [&](const std::string& body) {
    std::ofstream(dir / "k.pcd", std::ios::binary) << header << body;
    return error_of(R"({"t": 0, "type": "points", "pcd": "k.pcd"})", dir.string());
  };
  std::string body(48, '\x01');
  body.replace(0, 7, "COLUMNS");  // the data's first line
  const std::string at_start = error_for(body);
  EXPECT_NE(at_start.find("byte " + std::to_string(header.size()) +
                          " of the file starts a data line with the header keyword COLUMNS"),
            std::string::npos)
      << at_start;
  body = std::string(48, '\x01');
  body.replace(20, 6, "\nWIDTH");  // a later line
  EXPECT_NE(error_for(body).find("header keyword WIDTH"), std::string::npos);
  body = std::string(48, '\x01');
  body.replace(20, 6, "\n WIDT");  // not at a line's start, or not a keyword: read as data
  const std::string fine = error_for(body);
  EXPECT_EQ(fine, "(accepted)") << fine;
  std::filesystem::remove_all(dir);
}

TEST(SensorLog, CompressedPcdSizesAreCheckedAgainstTheFileAndTheHeader) {
  const auto dir = std::filesystem::temp_directory_path() / "contactfuse_sensor_log_compressed";
  std::filesystem::create_directories(dir);
  const auto read = [&](const std::string& bytes) {
    std::ofstream(dir / "c.pcd", std::ios::binary) << bytes;
    return parse(R"({"t": 0, "type": "points", "pcd": "c.pcd"})", dir.string());
  };
  const auto error_for = [&](const std::string& bytes) {
    std::ofstream(dir / "c.pcd", std::ios::binary) << bytes;
    return error_of(R"({"t": 0, "type": "points", "pcd": "c.pcd"})", dir.string());
  };
  // Two points (1, 2, 3) and (4, 5, 6), stored field by field (x x y y z z) as one LZF literal run.
  const float fields[6] = {1, 4, 2, 5, 3, 6};
  const std::string literal = std::string(1, char(23)) + std::string(reinterpret_cast<const char*>(fields), 24);
  const SensorRecord two = read(compressed_pcd(2, 25, 24, literal));
  ASSERT_EQ(two.points.size(), 2u);
  EXPECT_DOUBLE_EQ(two.points.y[1], 5.0);
  EXPECT_DOUBLE_EQ(two.points.z[0], 3.0);
  // 1000 points at the origin: one zero byte, then back references copying 264 bytes for 3. Better than
  // 64:1, which the old estimate of the least compressed size refused.
  std::string zeros = std::string(1, '\0') + std::string(1, '\0');
  for (int i = 0; i < 45; ++i) zeros += "\xE0\xFF" + std::string(1, '\0');
  zeros += "\xE0\x6E" + std::string(1, '\0');  // the last 119 bytes
  const SensorRecord origin = read(compressed_pcd(1000, static_cast<std::uint32_t>(zeros.size()), 12000, zeros));
  ASSERT_EQ(origin.points.size(), 1000u);
  EXPECT_DOUBLE_EQ(origin.points.x[999], 0.0);
  // A 1 KB file whose size words claim 4 GB used to make PCL allocate it; a compressed size beyond the
  // end of the file made it read past the end.
  const std::string padding(1000, '\0');
  EXPECT_NE(error_for(compressed_pcd(2, 25, 0xFFFFFFF0u, literal + padding))
                .find("unpacks to 4294967280 bytes, not the 2 points x 12 bytes"),
            std::string::npos)
      << error_for(compressed_pcd(2, 25, 0xFFFFFFF0u, literal + padding));
  EXPECT_NE(error_for(compressed_pcd(2, 100000, 24, literal))
                .find("the compressed data is 100000 bytes, more than the 25 the file holds"),
            std::string::npos)
      << error_for(compressed_pcd(2, 100000, 24, literal));
  EXPECT_NE(error_for(compressed_pcd(1000000, 1000, 12000000, padding))
                .find("1000 bytes of LZF data cannot unpack to 12000000 bytes"),
            std::string::npos)
      << error_for(compressed_pcd(1000000, 1000, 12000000, padding));
  const std::string words_only = compressed_pcd(2, 25, 24, "");
  EXPECT_NE(error_for(words_only.substr(0, words_only.size() - 8)).find("too short for its 2 points"),
            std::string::npos)
      << "the size words themselves missing";
  std::filesystem::remove_all(dir);
}

TEST(SensorLog, ATactileRecordForAnOversizedPadNeedsAllItsValues) {
  // sensors.yml refuses such pads; a SensorModel built in code is checked again here. With an int
  // rows · cols of 65536 × 65536 (0 once overflowed), a record with no values was accepted.
  SensorModel sensors;
  TactilePad pad;
  pad.id = "huge", pad.rows = 65536, pad.cols = 65536, pad.pitch_m = 0.001;
  sensors.pads.push_back(pad);
  pad.id = "none", pad.rows = 0, pad.cols = 0;
  sensors.pads.push_back(pad);
  const auto error_for = [&](const std::string& line) {
    SensorRecord r;
    try {
      parse_sensor_record(line, sensors, "", r);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(error_for(R"({"t": 0, "type": "tactile", "pad": "huge", "rows": 65536, "cols": 65536, "values": []})"),
            "pad \"huge\" is 65536 x 65536 taxels in the sensor model, beyond the limits (1 to 4096 each, at most "
            "1048576 taxels)");
  EXPECT_NE(error_for(R"({"t": 0, "type": "tactile", "pad": "none", "rows": 0, "cols": 0, "values": []})")
                .find("beyond the limits"),
            std::string::npos);
  // A pad within the limits still needs every value: an empty list is not a reading.
  EXPECT_NE(error_of(R"({"t": 0, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": []})")
                .find("rows x cols = 24 numbers"),
            std::string::npos);
}

TEST(SensorLog, AJointsRecordWithManyNamesIsReadInLinearTime) {
  // Each key was looked for among the record's keys before it (the repeated-key check): 1e5 names
  // took some 12 s a record.
  std::string record = R"({"t": 0, "type": "joints", "positions": {)";
  for (int i = 0; i < 100000; ++i) record += (i ? ", \"j" : "\"j") + std::to_string(i) + "\": 0.5";
  EXPECT_EQ(parse(record + "}}").joints.size(), 100000u);
  EXPECT_NE(error_of(record + R"(, "j99999": 1}})").find("field \"j99999\" appears twice"), std::string::npos);
}

TEST(SensorLog, BadRecordsNameWhatIsWrong) {
  const std::pair<std::string, std::string> cases[] = {
      {R"({"t": 0, "type": "smell"})", "type must be joints, hand, wrench, tactile, points, object_pose or scene"},
      {R"({"type": "joints", "positions": {}})", "missing field 't'"},
      {R"({"t": 0, "type": "joints", "positions": {"a": 1, "a": 2}})", "field \"a\" appears twice"},
      {R"({"t": 0, "type": "joints", "positions": {"a": "x"}})", "positions[\"a\"] must be a number"},
      {R"({"t": 0, "type": "joints", "positions": [1]})", "positions must be an object"},
      {R"({"t": 0, "type": "joints", "positions": {}, "colour": 1})", "unknown field \"colour\" in a joints record"},
      {R"({"t": 0, "type": "hand"})", "needs 'commanded' or 'actuated'"},
      {R"({"t": 0, "type": "hand", "actuated": 1})", "actuated must be true or false"},
      {R"({"t": 0, "type": "wrench", "wrench": [1, 2, 3]})", "wrench must be [fx, fy, fz, tx, ty, tz]"},
      {R"({"t": 0, "type": "wrench", "wrench": [1, 2, 3, 4, 5, 1e13]})", "wrench[5] = 1e+13 is beyond"},
      {R"({"t": 0, "type": "wrench", "wrench": [1, 2, 3, 4, 5, NaN]})", "malformed JSON"},
      {R"({"t": 0, "type": "tactile", "pad": "elbow", "rows": 8, "cols": 3, "values": []})",
       "pad \"elbow\" is not in the sensor model"},
      {R"({"t": 0, "type": "tactile", "pad": "palm", "rows": 8, "cols": 3, "values": []})",
       "is 8 x 8 taxels, the record says 8 x 3"},
      {R"({"t": 0, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": [1, 2]})",
       "rows x cols = 24 numbers"},
      {R"({"t": 0, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": )" + taxels(24, "-1") +
           "}",
       "values[0] = -1 is negative"},
      {R"({"t": 0, "type": "points"})", "exactly one of 'points' and 'pcd'"},
      {R"({"t": 0, "type": "points", "points": [], "pcd": "a.pcd"})", "exactly one of 'points' and 'pcd'"},
      {R"({"t": 0, "type": "points", "frame": "world", "points": []})", "frame must be \"camera\" or \"root\""},
      {R"({"t": 0, "type": "points", "points": [[1, 2]]})", "points[0] must be an array of 3 numbers"},
      {R"({"t": 0, "type": "points", "points": [[[[1, 2, 3]]]]})", "nested deeper"},
      {R"({"t": 0, "type": "points", "points": [[[1, 2, 3]]]})", "points[0] must be an array of 3 numbers"},
      {R"({"t": 0, "type": "object_pose", "position": [0, 0, 0], "orientation": [0, 0, 0, 2]})",
       "norm 2; a rotation quaternion"},
      {R"({"t": 0, "type": "object_pose", "position": [0, 0], "orientation": [0, 0, 0, 1]})",
       "position must be an array of 3"},
      {R"({"t": 0, "type": "object_pose", "position": [0, 0, 0]})", "missing field 'orientation'"},
      {std::string(R"({"t": 0, "type": "hand", "actuated": true})") + std::string(1, '\0'), "NUL byte at column 43"},
  };
  for (const auto& [line, reason] : cases)
    EXPECT_NE(error_of(line).find(reason), std::string::npos) << line << " -> " << error_of(line);
}

}  // namespace
}  // namespace contactfuse
