#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/frame_writer.hpp"
#include "io/fuse_log.hpp"
#include "contactfuse/streams/fuse_stream.hpp"

namespace contactfuse {
namespace {

struct RunResult {
  std::string out, err;
  FuseStats stats;
};

RunResult run(const std::string& log, int threads = 0) {
  IntegratorConfig config;
  config.threads = threads;
  Integrator integrator(config);
  std::istringstream in(log);
  std::ostringstream out, err;
  RunResult r;
  r.stats = fuse_stream(in, "in.jsonl", out, err, integrator);
  r.out = out.str(), r.err = err.str();
  return r;
}

const std::string kGood[] = {
    R"({"sources": ["a", "b"]})",
    R"({"t": 0.0, "source": "a", "points": [[0.001, 0.002, 0.003], [0.011, 0.002, 0.003]], "likelihood": [0.5, 0.25]})",
    R"({"t": 0.1, "source": "b", "type": "regular", "points": [[0.001, 0.002, 0.003]], "likelihood": 0.5, "force": [[0, 0, -3]]})",
    R"({"t": 0.2, "source": "a", "points": [[0.2, 0.2, 0.2]], "likelihood": 0.9})",
    R"({"t": 0.3, "source": "b", "type": "null", "points": [[0.2, 0.2, 0.2]], "likelihood": 0.1})",
    R"({"t": 0.35, "source": "b", "detach": true})",
    R"({"t": 0.4, "source": "a", "points": [], "likelihood": []})",
};

// Each bad record, the line it is inserted before (index into kGood), and what its message must say.
struct Bad {
  const char* record;
  const char* reason;
};
const Bad kBad[] = {
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0])", "malformed JSON"},
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0]], "likelihood": NaN})", "malformed JSON"},
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0]], "likelihood": 1e999})", "malformed JSON"},
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0]]})", "missing field 'likelihood'"},
    {R"({"source": "a", "points": [[0, 0, 0]], "likelihood": 1})", "missing field 't'"},
    {R"({"t": "100", "source": "a", "points": [[0, 0, 0]], "likelihood": 1})", "t must be a number"},
    {R"({"t": 100, "source": 7, "points": [[0, 0, 0]], "likelihood": 1})", "source must be a string"},
    {R"({"t": 100, "source": "a", "points": [[0, 0]], "likelihood": 1})", "points[0] must be an array of 3 numbers"},
    {R"({"t": 100, "source": "a", "type": "maybe", "points": [[0, 0, 0]], "likelihood": 1})", "type must be"},
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0]], "likelihood": 1, "colour": 3})", "unknown field \"colour\""},
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0], [1, 0, 0]], "likelihood": [0.1, 1.5]})",
     "point 1: likelihood 1.5 is outside [0, 1]"},
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0], [1, 0, 0]], "likelihood": [0.1]})",
     "likelihood has 1 values for 2 points"},
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0]], "likelihood": 1, "force": [[0, 0, 1], [0, 0, 1]]})",
     "force has 2 vectors for 1 points"},
    {R"({"t": -5, "source": "a", "points": [[0, 0, 0]], "likelihood": 1})", "time goes backwards"},
    {R"({"t": 100, "source": "a", "points": [[1e7, 0, 0]], "likelihood": 1})", "is outside the hypothesis space"},
    {R"({"t": 100, "source": "ghost", "detach": true})", "cannot detach source \"ghost\""},
    {R"({"sources": ["c", "c"]})", "sources lists \"c\" twice"},
    {R"([1, 2, 3])", "record must be a JSON object"},
    {R"({"t": 100, "t": 0.2, "source": "a", "points": [[0, 0, 0]], "likelihood": 1})", "field \"t\" appears twice"},
    {R"({"t": 100, "source": "a", "points": [[[0, 0, 0]]], "likelihood": 1})", "nested deeper"},
    {R"({"t": 100, "source": "a", "points": [], "likelihood": 5})", "likelihood 5 is outside [0, 1]"},
    {R"({"t": 100, "source": "a", "points": [[0, 0, 0]], "likelihood": 1, "force": [[1e300, 0, 0]]})",
     "force is NaN, infinite or beyond"},
    {R"({"t": 100, "source": "x\ny\u001b[31m", "detach": true})", R"(cannot detach source "x\u000ay\u001b[31m")"},
};

TEST(FuseStream, BadRecordsAreReportedWithTheirLineSkippedAndChangeNothing) {
  std::string clean, dirty;
  for (const auto& g : kGood) clean += g + "\n";
  // Interleave: bad records after the header and between the good ones (not before the header).
  std::vector<std::size_t> bad_lines;
  std::size_t line = 0, b = 0;
  for (std::size_t g = 0; g < std::size(kGood); ++g) {
    dirty += kGood[g] + "\n";
    ++line;
    for (int k = 0; k < 4 && b < std::size(kBad); ++k, ++b) {
      dirty += std::string(kBad[b].record) + "\n\n";  // a blank line too: not a record
      ++line;
      bad_lines.push_back(line);
      ++line;
    }
  }
  ASSERT_EQ(b, std::size(kBad));
  const RunResult want = run(clean), got = run(dirty);
  EXPECT_TRUE(want.err.empty()) << want.err;
  EXPECT_EQ(got.out, want.out) << "bad records must not change any frame";
  EXPECT_EQ(got.stats.rejected, std::size(kBad));
  EXPECT_EQ(got.stats.records, std::size(kGood) + std::size(kBad));
  EXPECT_EQ(got.stats.frames, want.stats.frames);
  std::istringstream messages(got.err);
  std::string message;
  for (std::size_t i = 0; i < std::size(kBad); ++i) {
    ASSERT_TRUE(std::getline(messages, message)) << "no message for bad record " << i;
    const std::string where = "in.jsonl:" + std::to_string(bad_lines[i]) + ": ";
    EXPECT_EQ(message.rfind(where, 0), 0u) << message << " (want " << where << ")";
    EXPECT_NE(message.find(kBad[i].reason), std::string::npos) << message << " (want " << kBad[i].reason << ")";
  }
  EXPECT_FALSE(std::getline(messages, message)) << "one line per bad record: " << message;
}

TEST(FuseStream, FramesRoundTripExactlyThroughTheJsonOutput) {
  std::string log;
  for (const auto& g : kGood) log += g + "\n";
  const RunResult r = run(log);
  std::istringstream lines(r.out);
  std::string line;
  std::vector<nlohmann::json> frames;
  while (std::getline(lines, line)) frames.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(frames.size(), 3u);  // at t = 0.1 (a and b), 0.3 (a, b), 0.4 (a alone after detach)
  EXPECT_EQ(frames[0]["t"].get<double>(), 0.1);
  const auto& c = frames[0]["contacts"];
  ASSERT_EQ(c.size(), 2u);
  // Voxel (0,0,0): 1 − 0.5·0.5 = 0.75 from a and b, with b's force; voxel (2,0,0): 0.25, adjacent? no:
  // indices 0 and 2 are two apart, so two contacts, heavier first.
  EXPECT_EQ(c[0]["mass"].get<double>(), 0.75);
  EXPECT_EQ(c[0]["sources"], (nlohmann::json{"a", "b"}));
  EXPECT_EQ(c[0]["force"], (nlohmann::json{0.0, 0.0, -3.0}));
  EXPECT_EQ(c[0]["position"][0].get<double>(), 0.0025);
  EXPECT_EQ(c[1]["mass"].get<double>(), 0.25);
  EXPECT_FALSE(c[1].contains("force"));
  // t = 0.3: the null entry vetoes the 0.9 voxel, the first two remain (timeout 1 s).
  EXPECT_EQ(frames[1]["contacts"].size(), 2u);
  EXPECT_EQ(frames[2]["t"].get<double>(), 0.4);

  Frame f;
  f.t_s = 0.1 + 0.2;  // 0.30000000000000004 must survive
  Contact k;
  k.position_m = {1.0 / 3.0, -2e-300, 12345.678901234567};
  k.sigma_m = 0.1, k.mass = 1.0 / 7.0, k.likelihood = 0.999999999999, k.voxels = 3, k.sources = {"x\"y\\z\n"};
  f.contacts.push_back(k);
  std::string text;
  append_frame_json(text, f);
  const auto back = nlohmann::json::parse(text);
  EXPECT_EQ(back["t"].get<double>(), f.t_s);
  EXPECT_EQ(back["contacts"][0]["position"][0].get<double>(), k.position_m.x());
  EXPECT_EQ(back["contacts"][0]["position"][1].get<double>(), k.position_m.y());
  EXPECT_EQ(back["contacts"][0]["position"][2].get<double>(), k.position_m.z());
  EXPECT_EQ(back["contacts"][0]["mass"].get<double>(), k.mass);
  EXPECT_EQ(back["contacts"][0]["sources"][0].get<std::string>(), k.sources[0]);
  EXPECT_FALSE(back.contains("contacts_dropped")) << "written only when the frame left contacts out";
  f.contacts_dropped = 12;
  text.clear();
  append_frame_json(text, f);
  EXPECT_EQ(nlohmann::json::parse(text)["contacts_dropped"].get<std::size_t>(), 12u);
}

TEST(FuseStream, MaxContactsBoundsAFrameAndTheLineCountsTheRest) {
  // Five isolated voxels, four of them past --max-contacts 1 (as `fuse --max-contacts 1` sets it).
  std::istringstream in(R"({"sources":["a"]}
{"t":0,"source":"a","points":[[0.5,0.5,0.5],[2.5,0.5,0.5],[4.5,0.5,0.5],[6.5,0.5,0.5],[8.5,0.5,0.5]],"likelihood":[0.2,0.3,0.9,0.4,0.5]}
)");
  std::ostringstream out;
  IntegratorConfig config;
  config.voxel_size_m = 1.0;
  config.condensation.max_contacts = 1;
  Integrator integrator(config);
  std::ostringstream err;
  (void)fuse_stream(in, "in.jsonl", out, err, integrator);
  const auto frame = nlohmann::json::parse(out.str());
  ASSERT_EQ(frame["contacts"].size(), 1u);
  EXPECT_EQ(frame["contacts"][0]["likelihood"].get<double>(), 0.9);
  EXPECT_EQ(frame["contacts_dropped"].get<std::size_t>(), 4u);
}

TEST(FuseStream, ShippedSampleIsCleanAndSameWithOneAndTwoThreads) {
  std::ifstream file(CONTACTFUSE_DATA_DIR "/sample_fuse.jsonl");
  ASSERT_TRUE(file) << "data/sample_fuse.jsonl is missing";
  const std::string log((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const RunResult one = run(log, 1), two = run(log, 2);
  EXPECT_EQ(one.stats.rejected, 0u) << one.err;
  EXPECT_GT(one.stats.frames, 5u);
  EXPECT_EQ(one.out, two.out);
}

TEST(FuseStream, CrOnlyLinesAreBlank) {
  const RunResult r = run("\r\n  \t\r\n{bad\n{\"sources\": [\"a\"]}\n");
  EXPECT_EQ(r.stats.records, 2u);
  EXPECT_EQ(r.stats.rejected, 1u);
  EXPECT_NE(r.err.find("in.jsonl:3: malformed JSON"), std::string::npos) << r.err;
}

TEST(FuseStream, ALaterSourcesRecordMakesFramesWaitForTheNewSources) {
  // a alone gives a frame per cloud; once b is declared, frames wait until b has delivered too.
  const RunResult r =
      run("{\"t\": 0, \"source\": \"a\", \"points\": [[0, 0, 0]], \"likelihood\": 1}\n"
          "{\"sources\": [\"a\", \"b\"]}\n"
          "{\"t\": 1, \"source\": \"a\", \"points\": [[0, 0, 0]], \"likelihood\": 1}\n"
          "{\"t\": 2, \"source\": \"b\", \"points\": [[0.1, 0, 0]], \"likelihood\": 1}\n");
  EXPECT_EQ(r.stats.rejected, 0u) << r.err;
  EXPECT_EQ(r.stats.frames, 2u);
  EXPECT_EQ(r.out.find("\"t\":1,"), std::string::npos) << "no frame before b delivered: " << r.out;
  EXPECT_NE(r.out.find("\"t\":2,"), std::string::npos) << r.out;
}

TEST(FuseStream, ANulByteRejectsTheWholeRecord) {
  std::string log = R"({"t":0,"source":"a","points":[[0,0,0]],"likelihood":1})";
  log += '\0';
  log += R"({"t":1,"source":"b","bogus":1})";
  log += "\n";
  const RunResult r = run(log);
  EXPECT_EQ(r.stats.rejected, 1u);
  EXPECT_EQ(r.stats.frames, 0u);
  EXPECT_NE(r.err.find("in.jsonl:1: record contains a NUL byte at column 55"), std::string::npos) << r.err;
}

TEST(FuseStream, OverlongRecordsAreRejectedWithoutParsing) {
  IntegratorConfig config;
  Integrator integrator(config);
  std::string big = R"({"t": 0, "source": "a", "points": [)";
  while (big.size() < 5000) big += "[0, 0, 0],";
  big += R"([0, 0, 0]], "likelihood": 0.1})";
  std::istringstream in(big + "\n" + R"({"t": 1, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.5})" + "\n");
  std::ostringstream out, err;
  FuseStreamOptions options;
  options.max_record_bytes = 4096;
  const FuseStats stats = fuse_stream(in, "in.jsonl", out, err, integrator, options);
  EXPECT_EQ(stats.rejected, 1u);
  EXPECT_EQ(stats.frames, 1u);
  EXPECT_NE(err.str().find("in.jsonl:1: record is " + std::to_string(big.size()) + " bytes; the limit is 4096"),
            std::string::npos)
      << err.str();
  EXPECT_NE(out.str().find("\"mass\":0.5,"), std::string::npos) << "the long record changed nothing: " << out.str();

  // A record of exactly the limit is accepted, with LF or CRLF: the '\r' is not part of it.
  std::string exact = R"({"t": 2, "source": "a", "points": [[0, 0, 0]], "likelihood": 0.25)";
  exact += std::string(options.max_record_bytes - exact.size() - 1, ' ') + "}";
  ASSERT_EQ(exact.size(), options.max_record_bytes);
  std::istringstream lf(exact + "\n" + exact + "\r\n" + exact + " \r\n");
  std::ostringstream out2, err2;
  Integrator second(config);
  const FuseStats s2 = fuse_stream(lf, "in.jsonl", out2, err2, second, options);
  EXPECT_EQ(s2.records, 3u);
  EXPECT_EQ(s2.frames, 2u) << err2.str();
  EXPECT_NE(err2.str().find("in.jsonl:3: record is 4097 bytes"), std::string::npos) << err2.str();
}

TEST(FuseLog, ParsesEveryRecordKind) {
  FuseRecord r;
  parse_fuse_record(R"({"sources": ["x", "y"]})", r);
  EXPECT_EQ(r.kind, FuseRecord::Kind::kHeader);
  EXPECT_EQ(r.sources, (std::vector<std::string>{"x", "y"}));
  parse_fuse_record(R"({"t": 2, "source": "x", "detach": true})", r);
  EXPECT_EQ(r.kind, FuseRecord::Kind::kDetach);
  EXPECT_EQ(r.cloud.source, "x");
  EXPECT_EQ(r.cloud.t_s, 2.0);
  parse_fuse_record(
      R"({"t": 1.5, "source": "s", "type": "support", "points": [[1, 2, 3], [4, 5, 6]], "likelihood": 0.5})", r);
  EXPECT_EQ(r.kind, FuseRecord::Kind::kCloud);
  EXPECT_EQ(r.cloud.type, HypothesisType::kSupport);
  EXPECT_EQ(r.cloud.likelihood, (std::vector<double>{0.5, 0.5}));
  EXPECT_EQ(r.cloud.z_m, (std::vector<double>{3, 6}));
  EXPECT_FALSE(r.cloud.has_force());
  EXPECT_THROW(parse_fuse_record(R"({"t": 1, "source": "x", "detach": false})", r), InputError);
  EXPECT_THROW(parse_fuse_record(R"({"sources": ["x", "x"]})", r), InputError);
  EXPECT_THROW(parse_fuse_record("", r), InputError);
}

}  // namespace
}  // namespace contactfuse
