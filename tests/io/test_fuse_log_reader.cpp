// FuseLogReader (the C API's and the Python module's reader): blank lines skipped, line numbers of the
// file, a record over the limit refused unparsed, bad records reported as PATH:LINE: and read past.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "io/fuse_log_reader.hpp"

namespace contactfuse {
namespace {

TEST(FuseLogReader, SkipsBlankLinesReportsBadRecordsWithTheirLineAndReadsOn) {
  const std::string path = ::testing::TempDir() + "fuse_log_reader.jsonl";
  {
    std::ofstream f(path);
    f << "\n  \t\n{\"sources\": [\"a\"]}\n"                                                   // lines 1-3
      << "{\"t\": 1, \"source\": \"a\", \"points\": [[0, 0, 0]], \"likelihood\": 0.5, \"pad\": \"" << std::string(80, 'x')
      << "\"}\n"                                                                               // 4: too long
      << "{\"t\": 1, \"source\": \"a\", \"points\": [[0, 0]], \"likelihood\": 0.5}\n"           // 5: bad point
      << "{\"t\": 2, \"source\": \"a\", \"points\": [[0, 0, 0]], \"likelihood\": 0.5}\r\n";    // 6: CRLF
  }
  FuseLogReader reader(path, 100);
  FuseRecord r;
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

}  // namespace
}  // namespace contactfuse
