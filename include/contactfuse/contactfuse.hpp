// contactfuse — the library's public C++ API in one include (tests/layout_check.py checks it has every
// public header but the simulation's, which contactfuse/simulation.hpp has). A frontend that only
// fuses clouds needs core/integrator.hpp; one that runs the generators on its own robot needs
// generators/generator_set.hpp, or streams/pipeline.hpp for the whole method a frame at a time.
//
//   core/        clouds, frames, errors, the voxel rule, the hypothesis space, condensation, the integrator
//   model/       robot (URDF, kinematics, spheres), its sensors, the scene of meshes (Embree)
//   generators/  the seed's generators (§4.4–4.5), the likelihood laws, the sensor-frame inputs
//                (sensor_frame.hpp), GeneratorSet for a whole frame, generator.hpp for your own
//   io/          the YAML run config of `contactfuse generate` and `run`
//   export/      the hypothesis space as PLY and OctoMap files
//   streams/     the `fuse`, `generate` and `run` jobs over C++ streams (what the CLI runs), batches,
//                Pipeline (the run job one sensor frame a step)
// Not here: sim/ (contactfuse::sim, contactfuse/simulation.hpp), the simulated touch experiment.
#pragma once

#include "contactfuse/core/condensation.hpp"
#include "contactfuse/core/contact_tracker.hpp"
#include "contactfuse/core/errors.hpp"
#include "contactfuse/core/hypothesis_space.hpp"
#include "contactfuse/core/integrator.hpp"
#include "contactfuse/core/types.hpp"
#include "contactfuse/core/voxel_grid.hpp"

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/scene.hpp"
#include "contactfuse/model/sensor_model.hpp"

#include "contactfuse/generators/force_torque_generator.hpp"
#include "contactfuse/generators/generator.hpp"
#include "contactfuse/generators/generator_set.hpp"
#include "contactfuse/generators/likelihood_laws.hpp"
#include "contactfuse/generators/pose_refinement.hpp"
#include "contactfuse/generators/range_generator.hpp"
#include "contactfuse/generators/sensor_frame.hpp"
#include "contactfuse/generators/simulator_generator.hpp"
#include "contactfuse/generators/steady_wrench.hpp"
#include "contactfuse/generators/surface_generators.hpp"
#include "contactfuse/generators/tactile_generator.hpp"
#include "contactfuse/generators/wrench_bias.hpp"

#include "contactfuse/ros/bag_topics.hpp"
#include "contactfuse/ros/ros_bag_output.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/export/space_export.hpp"

#include "contactfuse/streams/batch_run.hpp"
#include "contactfuse/streams/convert_stream.hpp"
#include "contactfuse/streams/fuse_stream.hpp"
#include "contactfuse/streams/generate_stream.hpp"
#include "contactfuse/streams/log_input.hpp"
#include "contactfuse/streams/pipeline.hpp"
