// contactfuse — a simulated depth camera (issue 9, design §3), Kinect v1 class: the seed's Tombatossals
// sensor (§4.4.1, §4.4.4), 640 × 480 at fx = 525 px, structured light over a 7.5 cm baseline.
//
//   Scene scene;  …object at its true pose, table, the robot as meshes…;  scene.commit();
//   PixelWindow roi = box_window(camera, pose, object_box, 0.05);      or the whole image: {}
//   PointCloudSoA cloud = render_depth(scene, camera, pose, {}, noise, roi);    root frame
//   PointCloudSoA object = segment_object(cloud, robot_spheres, perceived_position, {});
//
// One ray per pixel through the scene (Embree), each ray's pixel jittered (the lateral error of the
// projected pattern's correlation window); the hit's depth z gets axial noise σ(z) = a·z² (a Kinect's
// disparity error is constant in pixels, and z = f·b/d turns it into z²: Khoshelham & Elberink 2012,
// Nguyen et al. 2012) and is then rounded to the disparity ladder z = f·b/(k·step) (1/8 px sub-pixel
// disparity: 7.7 mm steps at 1.6 m). Pixels are dropped where the surface is seen at grazing incidence
// (the pattern does not come back), at random (dropout_probability), and outside the working range.
// The measured point is z along the *nominal* pixel's ray, in the root frame.
// segment_object() is the simple perception pipeline after it: no labels, only geometry, so that what
// it keeps is as imperfect as a real one (the table's rim, hand points beyond the margin stay).
#pragma once

#include <Eigen/Geometry>

#include "contactfuse/model/robot_model.hpp"
#include "contactfuse/model/scene.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/sim/sensor_models.hpp"

namespace contactfuse {

struct DepthCameraModelConfig {
  double axial_noise_per_m =
      1.5e-3;  ///< ≥ 0, a of σ(z) = a·z² [1/m]: 3.8 mm at 1.6 m (Nguyen et al. 2012: 3.9 mm there)
  double baseline_m = 0.075;  ///< > 0, projector–camera baseline of a Kinect v1
  double disparity_step_px = 0.125;  ///< ≥ 0, disparity resolution (Kinect v1: 1/8 px); 0: no quantisation
  double lateral_jitter_px = 0.8;  ///< ≥ 0, σ of each ray's pixel offset (design §3)
  double min_incidence_cos = 0.15;  ///< in [0, 1]: below this |cos| of the angle to the surface normal, no return
  double dropout_probability = 0.01;  ///< in [0, 1], per pixel: a random hole
  double min_range_m = 0.5;  ///< ≥ 0, Kinect v1 returns nothing nearer (0.4–0.8 m by mode)
  double max_range_m = 4.0;  ///< > min_range_m, … nor farther (its rated 4 m)
  /// > 0: a probe ray 0.1 px from a pixel's that lands farther than this in depth on the same mesh means
  /// an edge-on surface or a fold, and no return (the probes give the surface normal for the incidence)
  double max_depth_jump_m = 0.03;
  double noise_scale = 1.0;  ///< ≥ 0, multiplies a, the jitter and the dropout probability

  void validate() const;  ///< throws InputError naming the first bad field
  friend bool operator==(const DepthCameraModelConfig&, const DepthCameraModelConfig&) = default;
};

/// Pixels u in [u_begin, u_end), v in [v_begin, v_end); empty (the default) means the whole image.
struct PixelWindow {
  int u_begin = 0, v_begin = 0, u_end = 0, v_end = 0;
  [[nodiscard]] bool empty() const { return u_end <= u_begin || v_end <= v_begin; }
  friend bool operator==(const PixelWindow&, const PixelWindow&) = default;
};

/// The image window of a root-frame box grown by margin_m (its corners projected, clipped to the
/// image); the whole image when a corner is behind the camera, empty when the box is outside the view.
[[nodiscard]] PixelWindow box_window(const DepthCamera& camera, const Eigen::Isometry3d& camera_pose,
                                     const Eigen::AlignedBox3d& box, double margin_m);

/// A true depth z [m] as the camera reads it: + N(0, (a·z²·noise_scale)²), rounded to the disparity
/// ladder of focal length fx_px. NaN when it leaves the working range.
[[nodiscard]] double measured_depth_m(double z_m, double fx_px, const DepthCameraModelConfig& config,
                                      NoiseStream& noise);

/// The depth image of `scene` (committed) from the optical frame `camera_pose` (root frame: z forward,
/// x right, y down) over `window`, as points in the root frame, row-major pixel order. Draws a fixed
/// number of numbers per pixel from `noise`. Throws InputError for a bad config or camera.
[[nodiscard]] PointCloudSoA render_depth(const Scene& scene, const DepthCamera& camera,
                                         const Eigen::Isometry3d& camera_pose, const DepthCameraModelConfig& config,
                                         NoiseStream& noise, const PixelWindow& window = {});

/// Thresholds of the segmentation (not noise: `--noise` leaves them).
struct SegmentationConfig {
  double table_height_m = 0.0;  ///< finite, the table plane's z (the run config's scene.table_height_m)
  double table_margin_m = 0.01;  ///< ≥ 0, points at most this above the table are table (design §3)
  double robot_margin_m = 0.01;  ///< ≥ 0, points this close to a robot sphere's surface are robot (self filter)
  /// The crop box, relative to the perceived object position (root axes): the largest shipped object
  /// (the sprayer, 26 cm tall; the box, 8 cm half-length) grown by design §3's 8 cm.
  Eigen::Vector3d crop_min_m{-0.16, -0.16, -0.08};
  Eigen::Vector3d crop_max_m{0.16, 0.16, 0.34};  ///< > crop_min_m on every axis

  void validate() const;  ///< throws InputError naming the first bad field
  friend bool operator==(const SegmentationConfig&, const SegmentationConfig&) = default;
};

/// The points (root frame) inside the crop box around object_position_m, above the table band and
/// outside the robot's spheres grown by the margin (spheres as the robot model places them at the
/// joints the robot *reports*: the caller passes those).
[[nodiscard]] PointCloudSoA segment_object(const PointCloudSoA& points, const SphereCloud& robot,
                                           const Eigen::Vector3d& object_position_m,
                                           const SegmentationConfig& config = {});

}  // namespace contactfuse
