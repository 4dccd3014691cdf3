// The simdjson fast path must never accept a record differently from the reference parser.
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "io/fuse_log.hpp"
#include "io/fuse_record_parser.hpp"

namespace contactfuse {
namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the bits are the point (-0.0, NaN payloads)
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0) return false;
  return true;
}

void expect_same(const FuseRecord& fast, const FuseRecord& ref, const std::string& line) {
  ASSERT_EQ(fast.kind, ref.kind) << line;
  if (fast.kind == FuseRecord::Kind::kHeader) {
    EXPECT_EQ(fast.sources, ref.sources) << line;
    return;
  }
  const HypothesisCloud &a = fast.cloud, &b = ref.cloud;
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the bits are the point
  EXPECT_EQ(std::memcmp(&a.t_s, &b.t_s, sizeof(double)), 0) << line;
  EXPECT_EQ(a.source, b.source) << line;
  if (fast.kind == FuseRecord::Kind::kDetach) return;
  EXPECT_EQ(a.type, b.type) << line;
  EXPECT_EQ(a.replace, b.replace) << line;
  EXPECT_TRUE(same_bits(a.x_m, b.x_m) && same_bits(a.y_m, b.y_m) && same_bits(a.z_m, b.z_m)) << line;
  EXPECT_TRUE(same_bits(a.likelihood, b.likelihood)) << line;
  EXPECT_TRUE(same_bits(a.fx_n, b.fx_n) && same_bits(a.fy_n, b.fy_n) && same_bits(a.fz_n, b.fz_n)) << line;
}

/// Well-formed records and near misses of each: the fast path may take or leave each one, but what it
/// takes must equal the reference's result.
std::vector<std::string> corpus() {
  std::vector<std::string> lines = {
      R"({"sources": ["a", "b"]})",
      R"({"sources": []})",
      R"({"sources": ["a", "a"]})",
      R"({"sources": ["a", ""]})",
      R"({"sources": ["a"], "t": 1})",
      R"({"sources": "a"})",
      R"({"t": 1, "source": "a", "detach": true})",
      R"({"t": 1, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.5, "replace": true})",
      R"({"t": 1, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.5, "replace": false})",
      R"({"t": 1, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.5, "replace": 1})",
      R"({"t": 1, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.5, "replace": "yes"})",
      R"({"t": 1, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.5, "replace": true, "replace": true})",
      R"({"t": 1, "source": "a", "detach": false})",
      R"({"t": 1, "source": "a", "detach": 1})",
      R"({"t": 1, "source": "a", "detach": true, "points": []})",
      R"({"source": "a", "detach": true})",
      R"({"t": 1, "source": "a", "points": [], "likelihood": []})",
      R"({"t": 1, "source": "a", "points": [], "likelihood": 0.5})",
      R"({"t": 1, "source": "a", "points": [], "likelihood": 1.5})",
      R"({"t": -0, "source": "a", "points": [[-0, 0.0, -0.0]], "likelihood": 0})",
      R"({"t": 1E2, "source": "a", "points": [[1e-3, 2, -3.5]], "likelihood": [1]})",
      R"({"t": 18446744073709551615, "source": "a", "points": [[9007199254740993, -9223372036854775808, 1]], "likelihood": 1})",
      R"({"t": 123456789012345678901234567890, "source": "a", "points": [[0, 0, 0]], "likelihood": 1})",
      R"({"t": 0.1, "source": "\u0061\n", "type": "support", "points": [[0.1, 0.2, 0.3]], "likelihood": [0.25]})",
      R"({"t": 0.1, "source": "a", "type": "maybe", "points": [[0.1, 0.2, 0.3]], "likelihood": [0.25]})",
      R"({"t": 0.1, "source": "a", "type": "null", "points": [[0.1, 0.2, 0.3]], "likelihood": [0.25], "force": [[1, 2, 3]]})",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": [0.25], "force": [[1, 2]]})",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": [0.25], "force": []})",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3], [1, 2]], "likelihood": 0.1})",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": [0.25, 0.5]})",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": ["0.25"]})",
      R"({"t": 0.1, "t": 0.2, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": 1})",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": 1, "extra": null})",
      R"({"t": 0.1, "source": "a", "points": [[[0.1], 0.2, 0.3]], "likelihood": 1})",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": 1e999})",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": NaN})",
      R"(  {"t" : 0.1 , "source":"a","points":[ [0.1,0.2,0.3] ],"likelihood":1}  )",
      R"([{"t": 0.1}])",
      R"({"t": 0.1, "source": "a", "points": [[0.1, 0.2, 0.3]], "likelihood": 1)",
      "\xEF\xBB\xBF{\"t\": 0.1, \"source\": \"a\", \"points\": [], \"likelihood\": 1}",
      "{\"t\": 0.1, \"source\": \"\xFF\", \"points\": [], \"likelihood\": 1}",
  };
  // Random well-formed clouds with numbers in many spellings.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int r = 0; r < 200; ++r) {
    std::string line =
        R"({"t": )" + std::to_string(r) + R"(, "source": "s)" + std::to_string(r % 7) + R"(", "points": [)";
    const int n = static_cast<int>(rng() % 20);
    for (int i = 0; i < n; ++i) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s[%.17g, %.3e, %lld]", i ? "," : "", u(rng), u(rng),
                    static_cast<long long>(rng() % 1000) - 500);
      line += buf;
    }
    line += R"(], "likelihood": )" + std::to_string(static_cast<double>(rng() % 1000) / 1000.0) + "}";
    lines.push_back(line);
  }
  return lines;
}

TEST(FuseRecordParser, FastPathAgreesWithTheReferenceParser) {
  FuseRecordParser parser;
  std::size_t taken = 0;
  for (const std::string& line : corpus()) {
    FuseRecord fast, ref;
    const bool took = parser.parse_fast(line, fast);
    bool ref_ok = true;
    try {
      parse_fuse_record(line, ref);
    } catch (const InputError&) {
      ref_ok = false;
    }
    if (!took) continue;
    ++taken;
    ASSERT_TRUE(ref_ok) << "fast path took a record the reference rejects: " << line;
    expect_same(fast, ref, line);
  }
  EXPECT_GT(taken, 200u) << "the fast path must take the well-formed records";
}

TEST(FuseRecordParser, ParseThrowsExactlyTheReferenceMessage) {
  FuseRecordParser parser;
  for (const std::string& line : corpus()) {
    std::string fast_error = "accepted", ref_error = "accepted";
    FuseRecord a, b;
    try {
      parser.parse(line, a);
    } catch (const InputError& e) {
      fast_error = e.what();
    }
    try {
      parse_fuse_record(line, b);
    } catch (const InputError& e) {
      ref_error = e.what();
    }
    EXPECT_EQ(fast_error, ref_error) << line;
  }
}

TEST(FuseRecordParser, ReplaceIsABooleanFlagOfClouds) {
  FuseRecordParser parser;
  FuseRecord r;
  parser.parse(R"({"t": 1, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.5, "replace": true})", r);
  EXPECT_TRUE(r.cloud.replace);
  parser.parse(R"({"t": 1, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.5})", r);
  EXPECT_FALSE(r.cloud.replace) << "default false";
  try {
    parser.parse(R"({"t": 1, "source": "a", "points": [], "likelihood": 0.5, "replace": 1})", r);
    ADD_FAILURE() << "a number was taken for replace";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("replace must be true or false"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parser.parse(R"({"t": 1, "source": "a", "detach": true, "replace": true})", r), InputError)
      << "replace belongs to clouds, not detach records";
}

}  // namespace
}  // namespace contactfuse
