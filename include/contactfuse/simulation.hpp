// contactfuse::sim — the simulated touch experiment (docs/experiment.md, Table 4.1) in one include:
// inverse kinematics, exact ground truth against a mesh, the sensor models (seeded noise,
// force-torque, tactile, depth camera and segmentation, encoders), touch planning, resting poses,
// the runner and its measures and reports. Not part of the library a robot runs (contactfuse.hpp):
// link contactfuse::sim for it.
#pragma once

#include "contactfuse/sim/contact_truth.hpp"
#include "contactfuse/sim/depth_camera_model.hpp"
#include "contactfuse/sim/experiment_metrics.hpp"
#include "contactfuse/sim/experiment_report.hpp"
#include "contactfuse/sim/experiment_runner.hpp"
#include "contactfuse/sim/force_torque_model.hpp"
#include "contactfuse/sim/inverse_kinematics.hpp"
#include "contactfuse/sim/noise.hpp"
#include "contactfuse/sim/resting_pose.hpp"
#include "contactfuse/sim/sensor_models.hpp"
#include "contactfuse/sim/sphere_mesh.hpp"
#include "contactfuse/sim/tactile_model.hpp"
#include "contactfuse/sim/touch_planner.hpp"
