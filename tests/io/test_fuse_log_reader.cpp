// FuseLogReader (the C API's and the Python module's reader): blank lines skipped, line numbers of the
// file, a record over the limit refused unparsed, bad records reported as PATH:LINE: and read past;
// a .cfl log's bad chunks and its damage reported with their place, a .cfl sensor log refused.
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "io/cfl_records.hpp"
#include "io/cfl_writer.hpp"
#include "io/fuse_log_reader.hpp"

namespace contactfuse {
namespace {

TEST(FuseLogReader, SkipsBlankLinesReportsBadRecordsWithTheirLineAndReadsOn) {
  const std::string path = ::testing::TempDir() + "fuse_log_reader.jsonl";
  {
    std::ofstream f(path);
    f << "\n  \t\n{\"sources\": [\"a\"]}\n"  // lines 1-3
      << "{\"t\": 1, \"source\": \"a\", \"points\": [[0, 0, 0]], \"likelihood\": 0.5, \"pad\": \""
      << std::string(80, 'x') << "\"}\n"  // 4: too long
      << "{\"t\": 1, \"source\": \"a\", \"points\": [[0, 0]], \"likelihood\": 0.5}\n"  // 5: bad point
      << "{\"t\": 2, \"source\": \"a\", \"points\": [[0, 0, 0]], \"likelihood\": 0.5}\r\n";  // 6: CRLF
  }
  FuseLogReader reader(path, 100);
  FuseRecordView r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.kind, FuseRecord::Kind::kHeader);
  EXPECT_EQ(reader.line(), 3u);
  try {
    (void)reader.next(r);
    FAIL() << "a record over the limit was read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":4: record is ", 0), 0u) << e.what();
  }
  try {
    (void)reader.next(r);
    FAIL() << "a point of two coordinates was read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":5: ", 0), 0u) << e.what();
  }
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.kind, FuseRecord::Kind::kCloud);
  EXPECT_EQ(reader.line(), 6u);
  EXPECT_EQ(r.cloud.t_s, 2.0);
  EXPECT_FALSE(reader.next(r));
  EXPECT_THROW(FuseLogReader(path + ".missing", 100), FuseLogReader::ReadError);
}

TEST(FuseLogReader, ReadsCflLogsWithChunkNumbersAndReportsDamageOnce) {
  HypothesisCloud cloud;
  cloud.source = "a";
  cloud.t_s = 2.0;
  cloud.push_back(0.1, 0.2, 0.3, 0.5);
  std::ostringstream bytes;
  {
    cfl::Writer writer(bytes, cfl::Content::kClouds);
    writer.sources({"a"});
    std::string payload;
    cfl::encode_cloud(cloud, payload);
    payload[16] = 9;  // type 9: a well-formed chunk holding a bad record
    writer.chunk(cfl::ChunkKind::kCloud, payload);
    writer.cloud(cloud);
    writer.cloud(cloud);
  }
  const std::string whole = bytes.str();
  const std::string path = ::testing::TempDir() + "fuse_log_reader.cfl";
  {
    std::ofstream f(path, std::ios::binary);
    f << whole.substr(0, whole.size() - 20);  // the last cloud cut short
  }
  FuseLogReader reader(path, 1 << 20);
  EXPECT_TRUE(reader.is_cfl());
  FuseRecordView r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.kind, FuseRecord::Kind::kHeader);
  EXPECT_EQ(r.sources, std::vector<std::string>{"a"});
  try {
    (void)reader.next(r);
    FAIL() << "a cloud of type 9 was read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": chunk 2 (byte ", 0), 0u) << e.what();
  }
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(reader.line(), 3u);
  EXPECT_EQ(r.cloud.source, "a");
  ASSERT_EQ(r.cloud.size(), 1u);
  EXPECT_EQ(r.cloud.z_m[0], 0.3);
  try {
    (void)reader.next(r);
    FAIL() << "the cut chunk was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(", chunk 4: truncated"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(reader.next(r));  // the damage is reported once; the log ends there

  std::ostringstream sensors;
  { cfl::Writer writer(sensors, cfl::Content::kSensors); }
  {
    std::ofstream f(path, std::ios::binary);
    f << sensors.str();
  }
  EXPECT_THROW(FuseLogReader(path, 1 << 20), FuseLogReader::ReadError);
}

}  // namespace
}  // namespace contactfuse
