// Pipeline's readings (streams/pipeline.hpp) are refused as a sensor log's records are: the same
// checks (io/sensor_checks.hpp) in the same words, and a refused step changes nothing.
#include <gtest/gtest.h>

#include "contactfuse/streams/pipeline.hpp"
#include "io/sensor_log.hpp"

namespace contactfuse {
namespace {

const std::string kRobot = CONTACTFUSE_DATA_DIR "/robot";

const RobotDescription& robot() {
  static const RobotDescription m = load_robot_description(kRobot);
  return m;
}

std::string log_error(const std::string& line) {
  try {
    SensorRecord r;
    parse_sensor_record(line, robot().sensors, "", r);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string step_error(Pipeline& pipeline, const SensorReadings& r) {
  try {
    (void)pipeline.step(r);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string taxels(int n, const std::string& value) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? "," : "") + value;
  return s + "]";
}

TEST(Pipeline, RefusesWhatASensorLogRefusesInTheSameWords) {
  Pipeline pipeline(robot(), RunConfig{});
  struct Case {
    std::string record;  // the sensor log's record
    SensorReadings step;  // the same reading given to a step
    std::string reason;  // what both messages say
  };
  std::vector<Case> cases;
  {
    SensorReadings r;
    r.wrench = Wrench{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 1e13)};
    cases.push_back(
        {R"({"t": 1, "type": "wrench", "wrench": [1, 2, 3, 4, 5, 1e13]})", r, "wrench[5] = 1e+13 is beyond ±1e12"});
  }
  {
    SensorReadings r;
    r.tactile.push_back({"elbow", {}});
    cases.push_back({R"({"t": 1, "type": "tactile", "pad": "elbow", "rows": 8, "cols": 3, "values": []})", r,
                     "pad \"elbow\" is not in the sensor model"});
  }
  {
    SensorReadings r;
    r.tactile.push_back({"finger_1_tip", std::vector<double>(24, 0.0)});
    r.tactile.back().values[3] = -1;
    cases.push_back(
        {R"({"t": 1, "type": "tactile", "pad": "finger_1_tip", "rows": 8, "cols": 3, "values": [0, 0, 0, -1, )" +
             taxels(20, "0").substr(1) + "}",
         r, "values[3] = -1 is negative"});
  }
  {
    SensorReadings r;
    r.joints[""] = 0.5;
    cases.push_back({R"({"t": 1, "type": "joints", "positions": {"": 0.5}})", r, "has an empty joint name"});
  }
  for (Case& c : cases) {
    c.step.t_s = 1.0;
    const std::string from_log = log_error(c.record), from_step = step_error(pipeline, c.step);
    EXPECT_NE(from_log.find(c.reason), std::string::npos) << c.record << " -> " << from_log;
    EXPECT_NE(from_step.find(c.reason), std::string::npos) << c.reason << " -> " << from_step;
  }
  // A quaternion off norm 1: the object_pose record and object_pose() of a step's pose.
  EXPECT_NE(log_error(R"({"t": 1, "type": "object_pose", "position": [0, 0, 0], "orientation": [0, 0, 0, 2]})")
                .find("orientation has norm 2; a rotation quaternion has norm 1"),
            std::string::npos);
  EXPECT_THROW((void)object_pose(Eigen::Vector3d::Zero(), Eigen::Vector4d(0, 0, 0, 2)), InputError);
  // What a record's JSON cannot hold but a step's values can: a joint or a taxel that is not finite.
  SensorReadings nan_joint;
  nan_joint.t_s = 1.0;
  nan_joint.joints["arm_joint_1"] = std::nan("");
  EXPECT_NE(step_error(pipeline, nan_joint).find("joints[\"arm_joint_1\"] = nan is not finite"), std::string::npos)
      << step_error(pipeline, nan_joint);
  SensorReadings inf_taxel;
  inf_taxel.t_s = 1.0;
  inf_taxel.tactile.push_back({"finger_1_tip", std::vector<double>(24, 0.0)});
  inf_taxel.tactile.back().values[0] = std::numeric_limits<double>::infinity();
  EXPECT_NE(step_error(pipeline, inf_taxel).find("values[0] = inf is not finite"), std::string::npos)
      << step_error(pipeline, inf_taxel);
  // Every step above was refused whole: t = 1 is still ahead of the pipeline.
  SensorReadings good;
  good.t_s = 1.0;
  good.wrench = Wrench{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  EXPECT_EQ(step_error(pipeline, good), "(accepted)");
}

}  // namespace
}  // namespace contactfuse
