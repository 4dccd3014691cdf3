// The experiment's measures on hand-made frames, and its output files.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "contactfuse/sim/experiment_metrics.hpp"
#include "contactfuse/sim/experiment_report.hpp"

namespace contactfuse {
namespace {

Contact at(double x, double sigma, std::int64_t id) {
  Contact c;
  c.position_m = {x, 0, 0};
  c.sigma_m = sigma;
  c.id = id;
  return c;
}

TEST(ExperimentMetrics, DetectionEpsilonSigmaAndFalseContactsFollowTheDefinitions) {
  // True contact 0 at x = 0 in frames 1 and 2; contact 1 at x = 1 in frame 2 only.
  const std::vector<FrameTruth> truth = {{0.0, {}}, {0.1, {{0, {0, 0, 0}}}}, {0.2, {{0, {0, 0, 0}}, {1, {1, 0, 0}}}}};
  std::vector<Frame> frames(3);
  frames[0].t_s = 0.0, frames[0].contacts = {at(0.5, 0.01, 7)};  // before any truth: track 7 is false
  frames[1].t_s = 0.1, frames[1].contacts = {at(0.02, 0.004, 1), at(0.3, 0.01, 2)};
  frames[2].t_s = 0.2, frames[2].contacts = {at(0.04, 0.006, 1), at(0.3, 0.01, 2)};
  MetricsConfig config;
  config.detect_radius_m = 0.1;
  const TouchScore s = score_touch(truth, frames, config);
  ASSERT_EQ(s.contacts.size(), 2u);
  EXPECT_TRUE(s.contacts[0].detected);
  EXPECT_EQ(s.contacts[0].frames_in_contact, 2u);
  EXPECT_EQ(s.contacts[0].frames_detected, 2u);
  EXPECT_NEAR(s.contacts[0].epsilon_m, 0.03, 1e-12) << "mean of 2 cm and 4 cm";
  EXPECT_NEAR(s.contacts[0].sigma_m, 0.005, 1e-12) << "mean sigma of the nearest contacts";
  EXPECT_FALSE(s.contacts[1].detected) << "nothing within 10 cm of x = 1";
  EXPECT_NEAR(s.contacts[0].nearest_m, 0.02, 1e-12);
  EXPECT_NEAR(s.contacts[1].nearest_m, 0.7, 1e-12) << "the nearest contact, however far";
  EXPECT_EQ(s.false_contacts, 2u) << "tracks 7 and 2 never came near a true contact";

  // The table over two configurations.
  TouchScore other = s;
  other.configuration = "Force";
  TouchScore first = s;
  first.configuration = "Tactile";
  const auto rows = summarize({first, other, other}, {"Tactile", "Force", "Range"});
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].detected, 1u);
  EXPECT_EQ(rows[0].total, 2u);
  EXPECT_DOUBLE_EQ(rows[0].detection_rate, 0.5);
  EXPECT_NEAR(rows[0].epsilon_cm, 3.0, 1e-9);
  EXPECT_NEAR(rows[0].sigma_cm, 0.5, 1e-9);
  EXPECT_EQ(rows[1].total, 4u);
  EXPECT_EQ(rows[1].false_contacts, 4u);
  EXPECT_EQ(rows[2].total, 0u) << "a configuration with no touches is an empty row";
  EXPECT_EQ(detected_within({first, other}, "Tactile", 0.025), (std::pair<std::size_t, std::size_t>{1, 2}));
  EXPECT_EQ(detected_within({first, other}, "Tactile", 0.01), (std::pair<std::size_t, std::size_t>{0, 2}));
  EXPECT_THROW((void)score_touch(truth, frames, MetricsConfig{-1.0}), InputError);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ExperimentReport, TablesAndFigureCarryTheRows) {
  const auto dir = std::filesystem::temp_directory_path() / ("contactfuse_report_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  TableRow tactile{"Tactile", 1, 2, 0.5, 3.0, 0.5, 2}, range{"Range", 0, 2, 0.0, 0.0, 0.0, 0};
  write_table_csv({tactile, range}, (dir / "table.csv").string());
  EXPECT_EQ(slurp((dir / "table.csv").string()),
            "configuration,detected,total,detection_rate,epsilon_cm,sigma_cm,false_contacts\n"
            "Tactile,1,2,0.5000,3.000,0.500,2\nRange,0,2,0.0000,,,0\n");
  write_table_md({tactile}, {"Simulated."}, (dir / "table.md").string());
  const std::string md = slurp((dir / "table.md").string());
  EXPECT_NE(md.find("| Tactile | 1/2 (50.0 %) | 3.00 | ±0.50 | 2 | 9/43 (20.9 %) | 1.25 | ±0.20 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Simulated."), std::string::npos);
  TouchScore t;
  t.configuration = "Tactile", t.object = "box<1>", t.style = "pads";
  t.contacts = {{0, true, 2, 2, 0.03, 0.005}, {1, false, 1, 0, 0.0, 0.0}};
  // One touch of two contacts: the split by touch kind puts it with the multi-contact ones.
  EXPECT_EQ(touches_with({t}, true).size(), 1u);
  EXPECT_TRUE(touches_with({t}, false).empty());
  write_touches_csv({t}, (dir / "touches.csv").string());
  EXPECT_NE(slurp((dir / "touches.csv").string()).find("Tactile,box<1>,0,pads,0,1,2,2,3.000,0.500,0\nTactile,box<1>,0,pads,1,0,1,0,,,0\n"),
            std::string::npos);
  write_figure_svg({t}, {"Tactile"}, (dir / "figure.svg").string());
  const std::string svg = slurp((dir / "figure.svg").string());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("Tactile — 1/2 detected"), std::string::npos);
  EXPECT_NE(svg.find("box&lt;1&gt;"), std::string::npos) << "names are escaped";
  EXPECT_NE(svg.find("<rect x=\"61.0\""), std::string::npos) << "a bar in the first slot";
  EXPECT_NE(svg.find("<path d=\"M72.0"), std::string::npos) << "a cross in the second";
  EXPECT_THROW(write_table_csv({}, "/nonexistent/dir/t.csv"), OutputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace contactfuse
