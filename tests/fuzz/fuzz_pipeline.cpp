// The sensor-level C API (contactfuse/pipeline.h) with steps made of the input's bytes: times that
// stall or go back, NaN and huge joint values, unknown joints and pads, wrong taxel counts, NULL
// arrays, points in either frame, object poses with bad quaternions, hand flags out of range. Each
// input gets a fresh pipeline on the shipped robot, so inputs do not depend on each other.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "contactfuse/pipeline.h"

namespace {

struct Bytes {
  const std::uint8_t* data;
  std::size_t size, at = 0;
  template <class T>
  bool take(T& out) {
    if (at + sizeof(T) > size) return false;
    std::memcpy(&out, data + at, sizeof(T));
    at += sizeof(T);
    return true;
  }
};

const char* const kJoints[] = {"arm_joint_1", "arm_joint_4", "finger_1_proximal_joint", "finger_2_distal_joint",
                               "no_such_joint"};
const char* const kPads[] = {"finger_1_tip", "palm", "no_such_pad"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cf_pipeline* pipeline = nullptr;
  if (cf_pipeline_create(CONTACTFUSE_DATA_DIR "/robot", nullptr, 1, size > 0 && (data[0] & 1), &pipeline) != CF_OK)
    __builtin_trap();  // the shipped robot must load
  Bytes in{data, size, 1};
  for (int step = 0; step < 8; ++step) {
    std::uint8_t flags = 0, n = 0;
    cf_readings r;
    cf_readings_default(&r);
    if (!in.take(flags) || !in.take(n) || !in.take(r.t_s)) break;
    std::vector<const char*> names;
    std::vector<double> values, taxels, x, y, z;
    if (flags & 1) {  // joints
      for (std::uint8_t k = 0; k < n % 6; ++k) {
        double v = 0;
        if (!in.take(v)) break;
        names.push_back(kJoints[k % 5]), values.push_back(v);
      }
      r.joint_count = names.size(), r.joint_names = names.data(), r.joint_values = values.data();
      if (flags & 64) r.joint_names = nullptr;  // a NULL array with a count
    }
    if (flags & 2) {  // wrench
      r.has_wrench = 1;
      for (double& v : r.force_n) (void)in.take(v);
      for (double& v : r.torque_nm) (void)in.take(v);
    }
    cf_tactile pad{kPads[n % 3], 0, nullptr};
    if (flags & 4) {  // one pad, of n or 24 values
      const std::size_t count = (flags & 128) ? 24 : n;
      for (std::size_t k = 0; k < count; ++k) {
        double v = 0;
        if (!in.take(v)) break;
        taxels.push_back(v);
      }
      pad.size = taxels.size(), pad.values = taxels.empty() ? nullptr : taxels.data();
      r.tactile_count = 1, r.tactile = &pad;
    }
    if (flags & 8) {  // points
      r.has_points = 1;
      r.points_in_root_frame = n & 1;
      for (std::uint8_t k = 0; k < n; ++k) {
        double p[3];
        if (!in.take(p)) break;
        x.push_back(p[0]), y.push_back(p[1]), z.push_back(p[2]);
      }
      r.point_count = x.size(), r.x_m = x.data(), r.y_m = y.data(), r.z_m = z.data();
    }
    if (flags & 16) {  // object pose, on the shipped box
      r.has_object = 1;
      r.object_mesh = (n & 2) ? CONTACTFUSE_DATA_DIR "/objects/box.obj" : nullptr;
      for (double& v : r.object_position_m) (void)in.take(v);
      for (double& v : r.object_orientation_xyzw) (void)in.take(v);
    }
    if (flags & 32) {  // hand flags, possibly out of range
      std::int8_t c = 0, a = 0;
      (void)in.take(c), (void)in.take(a);
      r.hand_commanded = c, r.hand_actuated = a;
    }
    std::size_t frames = 0;
    if (cf_pipeline_step(pipeline, &r, &frames) == CF_OK) {
      for (std::size_t i = 0; i < frames; ++i) {
        const char* text = nullptr;
        if (cf_pipeline_frame_json(pipeline, i, &text, nullptr) != CF_OK || text == nullptr) __builtin_trap();
        cf_contact c;
        for (std::size_t k = 0; k < cf_pipeline_frame_contact_count(pipeline, i); ++k)
          if (cf_pipeline_frame_contact(pipeline, i, k, &c) != CF_OK) __builtin_trap();
      }
    } else if (cf_last_error()[0] == '\0') {
      __builtin_trap();  // a refusal always says why
    }
  }
  cf_pipeline_destroy(pipeline);
  return 0;
}
