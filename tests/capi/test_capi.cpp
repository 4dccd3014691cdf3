// The C API through libcontactfuse.so (this binary links only the shared library): statuses, messages,
// state left unchanged by a failing call, the per-thread error, frames, and the log reader. Compiling
// this file also proves the header is valid C++.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "contactfuse/contactfuse.h"

namespace {

struct Points {
  std::vector<double> x, y, z, p;
};

cf_cloud cloud_of(const Points& pts, const char* source, double t) {
  cf_cloud c{};
  c.source = source;
  c.t_s = t;
  c.type = CF_REGULAR;
  c.size = pts.x.size();
  c.x_m = pts.x.data(), c.y_m = pts.y.data(), c.z_m = pts.z.data(), c.likelihood = pts.p.data();
  return c;
}

cf_integrator* make(cf_config* changed = nullptr) {
  cf_config config;
  cf_config_default(&config);
  if (changed != nullptr) config = *changed;
  cf_integrator* fuser = nullptr;
  EXPECT_EQ(cf_integrator_create(&config, &fuser), CF_OK) << cf_last_error();
  return fuser;
}

TEST(CApi, VersionAndDefaults) {
  EXPECT_TRUE(std::regex_match(cf_version(), std::regex(R"(\d+\.\d+\.\d+)"))) << cf_version();
  cf_config config;
  cf_config_default(&config);
  EXPECT_EQ(config.voxel_size_m, 0.005);
  EXPECT_EQ(config.timeout_s, 1.0);
  EXPECT_EQ(config.method, CF_CLUSTER);
  EXPECT_EQ(config.threshold, 0.0);
  EXPECT_EQ(config.tracking, 0);
  EXPECT_EQ(config.end_after_frames, 1);
  EXPECT_EQ(config.max_cloud_points, size_t{1} << 24);  // the header's documented defaults
  EXPECT_EQ(config.max_voxels, size_t{1} << 22);
}

TEST(CApi, CloudsPastTheLimitsAreInvalidInputAndChangeNothing) {
  cf_config config;
  cf_config_default(&config);
  config.max_cloud_points = 3;
  config.max_voxels = 2;
  cf_integrator* fuser = nullptr;
  ASSERT_EQ(cf_integrator_create(&config, &fuser), CF_OK) << cf_last_error();
  Points four{{0.001, 0.002, 0.003, 0.004}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0.5, 0.5, 0.5, 0.5}};
  cf_cloud cloud = cloud_of(four, "a", 1.0);
  EXPECT_EQ(cf_add_cloud(fuser, &cloud, nullptr), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("max_cloud_points"), std::string::npos) << cf_last_error();
  Points three{{0.0025, 0.0075, 0.0125}, {0, 0, 0}, {0, 0, 0}, {0.5, 0.5, 0.5}};  // three voxels
  cloud = cloud_of(three, "a", 1.0);
  EXPECT_EQ(cf_add_cloud(fuser, &cloud, nullptr), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("max_voxels"), std::string::npos) << cf_last_error();
  ASSERT_EQ(cf_take_frame(fuser), CF_OK);
  EXPECT_EQ(cf_frame_contact_count(fuser), 0u) << "neither refused cloud reached the space";
  three.x.pop_back(), three.y.pop_back(), three.z.pop_back(), three.p.pop_back();
  cloud = cloud_of(three, "a", 1.0);
  ASSERT_EQ(cf_add_cloud(fuser, &cloud, nullptr), CF_OK) << cf_last_error();
  ASSERT_EQ(cf_take_frame(fuser), CF_OK);
  ASSERT_EQ(cf_frame_contact_count(fuser), 1u) << "two adjacent voxels, one cluster";
  cf_contact c;
  ASSERT_EQ(cf_frame_contact(fuser, 0, &c), CF_OK);
  EXPECT_EQ(c.voxels, 2u);
  cf_integrator_destroy(fuser);
  config.max_voxels = 0;
  EXPECT_EQ(cf_integrator_create(&config, &fuser), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("max_voxels must lie in"), std::string::npos) << cf_last_error();
}

TEST(CApi, AFrameOfMoreThanItsContactLimitCountsWhatItLeftOut) {
  cf_config config;
  cf_config_default(&config);
  cf_integrator* fuser = nullptr;
  ASSERT_EQ(cf_integrator_create(&config, &fuser), CF_OK) << cf_last_error();
  Points isolated;  // 1,100 voxels 1 cm apart on 5 mm voxels: a contact each
  for (int i = 0; i < 1100; ++i) {
    const int column = i % 100, row = i / 100;
    isolated.x.push_back(0.01 * column + 0.0025), isolated.y.push_back(0.01 * row + 0.0025);
    isolated.z.push_back(0.0025), isolated.p.push_back(0.5 + 0.0001 * i);
  }
  const cf_cloud cloud = cloud_of(isolated, "a", 1.0);
  ASSERT_EQ(cf_add_cloud(fuser, &cloud, nullptr), CF_OK) << cf_last_error();
  ASSERT_EQ(cf_take_frame(fuser), CF_OK);
  EXPECT_EQ(cf_frame_contact_count(fuser), 1024u);
  EXPECT_EQ(cf_frame_contacts_dropped(fuser), 76u);
  EXPECT_EQ(cf_frame_contacts_dropped(nullptr), 0u);
  cf_integrator_destroy(fuser);

  EXPECT_EQ(config.max_contacts, 1024u) << "cf_config_default";
  config.max_contacts = 10;
  ASSERT_EQ(cf_integrator_create(&config, &fuser), CF_OK) << cf_last_error();
  ASSERT_EQ(cf_add_cloud(fuser, &cloud, nullptr), CF_OK) << cf_last_error();
  ASSERT_EQ(cf_take_frame(fuser), CF_OK);
  EXPECT_EQ(cf_frame_contact_count(fuser), 10u);
  EXPECT_EQ(cf_frame_contacts_dropped(fuser), 1090u);
  cf_integrator_destroy(fuser);
  config.max_contacts = 0;
  EXPECT_EQ(cf_integrator_create(&config, &fuser), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("max_contacts"), std::string::npos) << cf_last_error();
}

TEST(CApi, BadConfigAndNullArgumentsAreStatusesWithMessages) {
  cf_config config;
  cf_config_default(&config);
  config.voxel_size_m = 0.0;
  cf_integrator* fuser = reinterpret_cast<cf_integrator*>(&config);  // overwritten with NULL on failure
  EXPECT_EQ(cf_integrator_create(&config, &fuser), CF_INVALID_INPUT);
  EXPECT_EQ(fuser, nullptr);
  EXPECT_NE(std::string(cf_last_error()).find("voxel"), std::string::npos) << cf_last_error();
  config.voxel_size_m = 0.005;
  config.method = static_cast<cf_condensation>(2 + 1);  // no such method (written as C callers could)
  EXPECT_EQ(cf_integrator_create(&config, &fuser), CF_INVALID_INPUT);
  EXPECT_EQ(cf_integrator_create(&config, nullptr), CF_INVALID_ARGUMENT);
  EXPECT_EQ(cf_add_cloud(nullptr, nullptr, nullptr), CF_INVALID_ARGUMENT);
  EXPECT_NE(std::string(cf_last_error()).find("cf_add_cloud: integrator is NULL"), std::string::npos)
      << cf_last_error();
  EXPECT_EQ(cf_take_frame(nullptr), CF_INVALID_ARGUMENT);
  cf_integrator_destroy(nullptr);  // accepted
  cf_log_close(nullptr);
}

TEST(CApi, AFrameOfOneVoxel) {
  cf_integrator* fuser = make();
  const char* sources[] = {"tactile"};
  ASSERT_EQ(cf_declare_sources(fuser, sources, 1), CF_OK);
  const Points pts{{0.0021, 0.0024}, {0.0011, 0.0012}, {0.0031, 0.0032}, {0.25, 0.25}};
  const cf_cloud cloud = cloud_of(pts, "tactile", 0.5);
  int ready = 0;
  ASSERT_EQ(cf_add_cloud(fuser, &cloud, &ready), CF_OK) << cf_last_error();
  ASSERT_EQ(ready, 1);
  EXPECT_EQ(cf_frame_time(fuser), 0.5);
  ASSERT_EQ(cf_frame_contact_count(fuser), 1u);
  cf_contact c;
  ASSERT_EQ(cf_frame_contact(fuser, 0, &c), CF_OK);
  EXPECT_DOUBLE_EQ(c.position_m[0], 0.0025);  // the voxel's centre
  EXPECT_DOUBLE_EQ(c.mass, 0.5);  // rule 2: the points' likelihoods add up in their voxel
  EXPECT_EQ(c.voxels, 1u);
  EXPECT_EQ(c.has_force, 0);
  EXPECT_EQ(c.id, -1);
  ASSERT_EQ(c.source_count, 1u);
  EXPECT_STREQ(cf_frame_contact_source(fuser, 0, 0), "tactile");
  EXPECT_EQ(cf_frame_contact_source(fuser, 0, 1), nullptr);
  EXPECT_EQ(cf_frame_contact(fuser, 1, &c), CF_INVALID_ARGUMENT);
  const char* text = nullptr;
  size_t length = 0;
  ASSERT_EQ(cf_frame_json(fuser, 0, &text, &length), CF_OK);
  EXPECT_EQ(std::string(text, length).rfind("{\"t\":0.5,\"contacts\":[{\"position\":[0.0025,", 0), 0u) << text;
  EXPECT_EQ(text[length - 1], '\n');
  cf_integrator_destroy(fuser);
}

TEST(CApi, AFailingCallChangesNothing) {
  cf_integrator* fuser = make();
  Points pts{{0.01}, {0.0}, {0.0}, {0.5}};
  cf_cloud cloud = cloud_of(pts, "a", 1.0);
  ASSERT_EQ(cf_add_cloud(fuser, &cloud, nullptr), CF_OK);
  Points bad = pts;
  bad.x[0] = NAN;
  cf_cloud nan_cloud = cloud_of(bad, "a", 2.0);
  EXPECT_EQ(cf_add_cloud(fuser, &nan_cloud, nullptr), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("NaN"), std::string::npos) << cf_last_error();
  cloud.t_s = 0.5;  // before the newest time read
  EXPECT_EQ(cf_add_cloud(fuser, &cloud, nullptr), CF_INVALID_INPUT);
  cloud.fx_n = pts.x.data();  // one force array of three
  cloud.t_s = 3.0;
  EXPECT_EQ(cf_add_cloud(fuser, &cloud, nullptr), CF_INVALID_INPUT);
  EXPECT_NE(std::string(cf_last_error()).find("fx, fy, fz"), std::string::npos) << cf_last_error();
  // None of it reached the space: the frame is the first cloud's alone.
  ASSERT_EQ(cf_take_frame(fuser), CF_OK);
  ASSERT_EQ(cf_frame_contact_count(fuser), 1u);
  cf_contact c;
  ASSERT_EQ(cf_frame_contact(fuser, 0, &c), CF_OK);
  EXPECT_DOUBLE_EQ(c.mass, 0.5);
  EXPECT_EQ(cf_detach(fuser, "nobody", 3.0), CF_INVALID_INPUT);
  cf_integrator_destroy(fuser);
}

TEST(CApi, TheLastErrorIsPerThread) {
  EXPECT_EQ(cf_take_frame(nullptr), CF_INVALID_ARGUMENT);
  const std::string mine = cf_last_error();
  std::string theirs = "unset";
  std::thread([&] { theirs = cf_last_error(); }).join();
  EXPECT_EQ(theirs, "");
  EXPECT_EQ(cf_last_error(), mine);
}

TEST(CApi, LogReaderReportsABadRecordAndReadsOn) {
  const std::string path = ::testing::TempDir() + "capi_log.jsonl";
  {
    std::ofstream f(path);
    f << "{\"sources\": [\"a\"]}\n\n{\"t\": 1, \"source\": \"a\", \"points\": [[0, 0]], \"likelihood\": 0.5}\n"
      << "{\"t\": 1, \"source\": \"a\", \"type\": \"regular\", \"points\": [[0.001, 0, 0], [0.002, 0, 0]], "
         "\"likelihood\": [0.5, 0.25]}\n"
      << "{\"t\": 2, \"source\": \"a\", \"detach\": true}\n{\"sources\": [\"b\"]}\n";
  }
  cf_log* log = nullptr;
  ASSERT_EQ(cf_log_open(path.c_str(), &log), CF_OK) << cf_last_error();
  cf_record r;
  int has = 0;
  ASSERT_EQ(cf_log_next(log, &r, &has), CF_OK);
  ASSERT_EQ(has, 1);
  EXPECT_EQ(r.kind, CF_RECORD_HEADER);
  ASSERT_EQ(r.source_count, 1u);
  EXPECT_STREQ(r.sources[0], "a");
  EXPECT_EQ(cf_log_next(log, &r, &has), CF_INVALID_INPUT);  // line 3: a point of two coordinates
  EXPECT_EQ(std::string(cf_last_error()).rfind(path + ":3: ", 0), 0u) << cf_last_error();
  ASSERT_EQ(cf_log_next(log, &r, &has), CF_OK);
  ASSERT_EQ(has, 1);
  EXPECT_EQ(r.kind, CF_RECORD_CLOUD);
  EXPECT_EQ(r.line, 4u);
  ASSERT_EQ(r.cloud.size, 2u);
  EXPECT_EQ(r.cloud.likelihood[1], 0.25);
  EXPECT_EQ(r.cloud.fx_n, nullptr);
  EXPECT_EQ(r.source_count, 0u) << "a cloud record carries no header fields";
  EXPECT_EQ(r.sources, nullptr);
  ASSERT_EQ(cf_log_next(log, &r, &has), CF_OK);  // a detach: source and time only
  ASSERT_EQ(has, 1);
  EXPECT_EQ(r.kind, CF_RECORD_DETACH);
  EXPECT_STREQ(r.cloud.source, "a");
  EXPECT_EQ(r.cloud.t_s, 2.0);
  EXPECT_EQ(r.cloud.size, 0u);
  EXPECT_EQ(r.cloud.x_m, nullptr);
  ASSERT_EQ(cf_log_next(log, &r, &has), CF_OK);  // a header again: no cloud fields
  ASSERT_EQ(has, 1);
  EXPECT_EQ(r.kind, CF_RECORD_HEADER);
  EXPECT_EQ(r.cloud.source, nullptr);
  EXPECT_EQ(r.cloud.size, 0u);
  ASSERT_EQ(cf_log_next(log, &r, &has), CF_OK);
  EXPECT_EQ(has, 0);
  cf_log_close(log);
  EXPECT_EQ(cf_log_open((path + ".missing").c_str(), &log), CF_IO_ERROR);
  EXPECT_EQ(log, nullptr);
  EXPECT_NE(std::string(cf_last_error()).find("cannot open"), std::string::npos);
}

}  // namespace
