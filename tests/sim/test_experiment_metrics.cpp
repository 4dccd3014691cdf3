// The experiment's measures on hand-made frames, and its output files.
#include <cmath>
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

ContactEvent started(std::int64_t id, double x) {
  ContactEvent e;
  e.event = ContactEventType::kStarted, e.id = id, e.position_m = {x, 0, 0};
  return e;
}

TEST(ExperimentMetrics, StrictMeasuresAreOneToOneAtTheLastFrame) {
  // Two true contacts 1.5 cm apart (two pads), from t = 0.1 (no force yet) to the hold's last frame 0.3.
  const Eigen::Vector3d a{0, 0, 0}, b{0.015, 0, 0};
  const std::vector<FrameTruth> truth = {{0.0, {}},
                                         {0.1, {{0, a, 0.0}, {1, b, 0.0}}},
                                         {0.2, {{0, a, 2.0}, {1, b, 2.0}}},
                                         {0.3, {{0, a, 4.0}, {1, b, 4.0}}}};
  std::vector<Frame> frames(4);
  frames[0].t_s = 0.0;
  frames[1].t_s = 0.1;
  frames[2].t_s = 0.2, frames[2].contacts = {at(0.0075, 0.004, 1)}, frames[2].events = {started(1, 0.0075)};
  // The hold: one contact midway (within 2 cm of both true ones) and one 5 cm away.
  frames[3].t_s = 0.3, frames[3].contacts = {at(0.0075, 0.003, 1), at(0.05, 0.01, 2)},
  frames[3].events = {started(2, 0.05)};
  const TouchScore s = score_touch(truth, frames, MetricsConfig{});
  ASSERT_EQ(s.contacts.size(), 2u);
  EXPECT_EQ(s.contacts_at_end(), 2u);
  EXPECT_TRUE(s.contacts[0].matched) << "nearest pair first; a tie goes to the true contact listed first";
  EXPECT_FALSE(s.contacts[1].matched) << "one reported contact serves one true contact only";
  EXPECT_FALSE(s.detected()) << "a touch counts when every contact at its end is matched";
  EXPECT_NEAR(s.contacts[0].epsilon_m, 0.0075, 1e-12);
  EXPECT_NEAR(s.contacts[0].sigma_m, 0.003, 1e-12) << "the sigma of the matched contact at the last frame";
  EXPECT_EQ(s.false_contacts, 1u) << "the contact 5 cm away is unmatched at the hold";
  EXPECT_EQ(s.contacts[0].frames_in_contact, 3u);
  EXPECT_EQ(s.contacts[0].frames_matched, 2u) << "matched at 0.2 and 0.3, nothing reported at 0.1";
  EXPECT_EQ(s.contacts[1].frames_matched, 0u);
  ASSERT_TRUE(s.latency_s.has_value());
  EXPECT_NEAR(*s.latency_s, 0.0, 1e-12)
      << "force reached 0.1 N at 0.2, and the started event near a true contact came then";
  // The loose measure: both true contacts "detected" by the one contact within 10 cm in any frame.
  EXPECT_TRUE(s.contacts[0].detected_any_frame);
  EXPECT_TRUE(s.contacts[1].detected_any_frame);
  EXPECT_EQ(s.false_tracks_any_frame, 0u) << "track 2 is within 10 cm of a true contact";

  // A contact found early and lost at the hold is not detected, however good it was before.
  std::vector<Frame> lost = frames;
  lost[3].contacts.clear();
  lost[3].events.clear();
  const TouchScore l = score_touch(truth, lost, MetricsConfig{});
  EXPECT_FALSE(l.contacts[0].matched);
  EXPECT_TRUE(l.contacts[0].detected_any_frame);
  EXPECT_EQ(l.false_contacts, 0u);
  // A missing last frame (a source never delivered) scores as nothing reported.
  const TouchScore m = score_touch(truth, {frames[0], frames[1], frames[2]}, MetricsConfig{});
  EXPECT_FALSE(m.contacts[0].matched);

  // Latency: a started event far from every true contact does not count; a later near one does.
  std::vector<Frame> late = frames;
  late[2].events = {started(1, 0.3)};
  late[3].events = {started(2, 0.001)};
  const TouchScore t = score_touch(truth, late, MetricsConfig{});
  ASSERT_TRUE(t.latency_s.has_value());
  EXPECT_NEAR(*t.latency_s, 0.1, 1e-12);

  // A tighter radius: the midway contact (7.5 mm off) is no longer a match.
  MetricsConfig tight;
  tight.match_radius_m = 0.005;
  EXPECT_FALSE(score_touch(truth, frames, tight).contacts[0].matched);
  EXPECT_THROW((void)score_touch(truth, frames, MetricsConfig{-1.0}), InputError);
  EXPECT_THROW((void)score_touch(truth, frames, MetricsConfig{0.02, 0.1, std::nan("")}), InputError);

  // The table: strict counts, touches, persistence pooled over contacts, and the loose comparison.
  TouchScore first = s, other = s;
  first.configuration = "Tactile", other.configuration = "Force";
  TouchScore single = score_touch({{0.3, {{0, a, 4.0}}}}, {frames[3]}, MetricsConfig{});
  single.configuration = "Force";
  const auto rows = summarize({first, other, single}, {"Tactile", "Force", "Range"});
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].detected, 1u);
  EXPECT_EQ(rows[0].total, 2u);
  EXPECT_DOUBLE_EQ(rows[0].detection_rate, 0.5);
  EXPECT_NEAR(rows[0].epsilon_cm, 0.75, 1e-9);
  EXPECT_NEAR(rows[0].sigma_cm, 0.3, 1e-9);
  EXPECT_EQ(rows[0].false_contacts, 1u);
  EXPECT_EQ(rows[0].touches_detected, 0u);
  EXPECT_EQ(rows[0].touches_total, 1u);
  EXPECT_NEAR(rows[0].persistence, 2.0 / 6.0, 1e-12);
  EXPECT_EQ(rows[0].detected_any_frame, 2u);
  EXPECT_EQ(rows[1].touches_detected, 1u) << "the single-contact touch is detected";
  EXPECT_EQ(rows[1].touches_total, 2u);
  EXPECT_EQ(rows[1].total, 3u);
  EXPECT_EQ(rows[2].total, 0u) << "a configuration with no touches is an empty row";
  EXPECT_FALSE(rows[2].latency_s.has_value());
  EXPECT_EQ(touches_with({s, single}, true).size(), 1u);
  EXPECT_EQ(touches_with({s, single}, false).size(), 1u);
}

TEST(ExperimentMetrics, OneToOneMatchingTakesTheNearestPairsFirst) {
  // Truth 0 at 0, truth 1 at 1 cm; reported at 0.9 cm and 2.5 cm: greedy gives (1, 0) first (1 mm),
  // then truth 0 is 2.5 cm from the other, beyond 2 cm: one match only.
  const auto pairs = match_one_to_one({{0, 0, 0}, {0.01, 0, 0}}, {{0.009, 0, 0}, {0.025, 0, 0}}, 0.02);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], (std::pair<std::size_t, std::size_t>{1, 0}));
  EXPECT_EQ(match_one_to_one({{0, 0, 0}}, {{0.03, 0, 0}, {0.001, 0, 0}}, 0.02).at(0).second, 1u);
  EXPECT_TRUE(match_one_to_one({}, {{0, 0, 0}}, 0.02).empty());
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
  TableRow tactile;
  tactile.configuration = "Tactile", tactile.detected = 1, tactile.total = 2, tactile.detection_rate = 0.5,
  tactile.epsilon_cm = 3.0, tactile.sigma_cm = 0.5, tactile.false_contacts = 2, tactile.touches_detected = 0,
  tactile.touches_total = 1, tactile.persistence = 0.25, tactile.latency_s = 0.1, tactile.latency_touches = 1,
  tactile.detected_any_frame = 2, tactile.epsilon_any_frame_cm = 4.0;
  TableRow range;
  range.configuration = "Range", range.total = 2, range.touches_total = 1;
  write_table_csv({tactile, range}, (dir / "table.csv").string());
  EXPECT_EQ(
      slurp((dir / "table.csv").string()),
      "configuration,detected,total,detection_rate,epsilon_cm,sigma_cm,false_contacts,touches_detected,touches_total,"
      "persistence,latency_s,detected_10cm_any_frame,epsilon_10cm_any_frame_cm\n"
      "Tactile,1,2,0.5000,3.000,0.500,2,0,1,0.2500,0.100,2,4.000\nRange,0,2,0.0000,,,0,0,1,0.0000,,0,\n");
  write_table_md({tactile}, {"Simulated."}, (dir / "table.md").string());
  const std::string md = slurp((dir / "table.md").string());
  EXPECT_NE(md.find("| Tactile | 1/2 (50.0 %) | 0/1 (0.0 %) | 3.00 | ±0.50 | 2 | 25.0 % | 0.10 (1) | 2/2, 4.00 cm | "
                    "9/43 (20.9 %) | 1.25 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("Simulated."), std::string::npos);
  TouchScore t;
  t.configuration = "Tactile", t.object = "box<1>", t.style = "pads";
  ContactScore hit, miss;
  hit.id = 0, hit.in_last_frame = true, hit.matched = true, hit.epsilon_m = 0.03, hit.sigma_m = 0.005,
  hit.frames_in_contact = 2, hit.frames_matched = 2, hit.detected_any_frame = true, hit.epsilon_any_frame_m = 0.03;
  miss.id = 1, miss.in_last_frame = true, miss.frames_in_contact = 1;
  t.contacts = {hit, miss};
  // One touch of two contacts: the split by touch kind puts it with the multi-contact ones.
  EXPECT_EQ(touches_with({t}, true).size(), 1u);
  EXPECT_TRUE(touches_with({t}, false).empty());
  write_touches_csv({t}, (dir / "touches.csv").string());
  EXPECT_NE(
      slurp((dir / "touches.csv").string())
          .find("Tactile,box<1>,0,pads,0,1,1,3.000,0.500,2,2,0,,1,3.000\nTactile,box<1>,0,pads,1,1,0,,,1,0,0,,0,\n"),
      std::string::npos);
  write_figure_svg({t}, {"Tactile"}, (dir / "figure.svg").string());
  const std::string svg = slurp((dir / "figure.svg").string());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("Tactile — 1/2 matched at the hold"), std::string::npos);
  EXPECT_NE(svg.find("box&lt;1&gt;"), std::string::npos) << "names are escaped";
  EXPECT_NE(svg.find("<rect x=\"61.0\""), std::string::npos) << "a bar in the first slot";
  EXPECT_NE(svg.find("<path d=\"M72.0"), std::string::npos) << "a cross in the second";
  EXPECT_THROW(write_table_csv({}, "/nonexistent/dir/t.csv"), OutputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace contactfuse
