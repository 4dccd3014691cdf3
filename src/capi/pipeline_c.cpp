// The sensor-level C API (include/contactfuse/pipeline.h) over contactfuse::Pipeline. Built into
// libcontactfuse_pipeline.so together with the rest of the C API (src/capi/contactfuse_c.cpp).
#include "contactfuse/pipeline.h"

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "capi/capi_support.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/streams/pipeline.hpp"
#include "io/frame_writer.hpp"
#include "util/text_format.hpp"

struct cf_pipeline {
  contactfuse::Pipeline pipeline;
  std::vector<contactfuse::Frame> frames;  // the last step's
  std::string messages;  // the last step's warnings and failures
  std::string json;  // cf_pipeline_frame_json's text
};

namespace {

using namespace contactfuse::capi;

/// A C tri-state flag: 1 or 0, or -1 for "unchanged" (nothing).
std::optional<bool> optional_flag(int value, const char* what) {
  if (value == -1) return std::nullopt;
  if (value != 0 && value != 1)
    throw contactfuse::InputError(std::string(what) + " must be 1, 0 or -1 (unchanged), got " + std::to_string(value));
  return value == 1;
}

/// The caller's readings as a step's (copied: a step keeps nothing of the caller's arrays).
contactfuse::SensorReadings to_readings(const cf_readings& c) {
  using contactfuse::InputError;
  contactfuse::SensorReadings r;
  r.t_s = c.t_s;
  if (c.joint_count > 0 && (c.joint_names == nullptr || c.joint_values == nullptr))
    throw InputError(std::to_string(c.joint_count) + " joints with a NULL name or value array");
  for (std::size_t i = 0; i < c.joint_count; ++i) {
    if (c.joint_names[i] == nullptr) throw InputError("joint name " + std::to_string(i) + " is NULL");
    r.joints[c.joint_names[i]] = c.joint_values[i];
  }
  r.hand_commanded = optional_flag(c.hand_commanded, "hand_commanded");
  r.hand_actuated = optional_flag(c.hand_actuated, "hand_actuated");
  if (c.has_wrench)
    r.wrench = contactfuse::Wrench{Eigen::Vector3d(c.force_n[0], c.force_n[1], c.force_n[2]),
                                   Eigen::Vector3d(c.torque_nm[0], c.torque_nm[1], c.torque_nm[2])};
  if (c.tactile_count > 0 && c.tactile == nullptr)
    throw InputError(std::to_string(c.tactile_count) + " tactile readings in a NULL array");
  for (std::size_t k = 0; k < c.tactile_count; ++k) {
    const cf_tactile& t = c.tactile[k];
    if (t.pad == nullptr) throw InputError("tactile reading " + std::to_string(k) + " has a NULL pad id");
    if (t.size > 0 && t.values == nullptr) throw InputError("tactile pad " + std::string(t.pad) + " has NULL values");
    contactfuse::TactileReading reading;
    reading.pad = t.pad;
    if (t.size > 0) reading.values.assign(t.values, t.values + t.size);
    r.tactile.push_back(std::move(reading));
  }
  if (c.has_points) {
    if (c.point_count > 0 && (c.x_m == nullptr || c.y_m == nullptr || c.z_m == nullptr))
      throw InputError(std::to_string(c.point_count) + " points with a NULL coordinate array");
    contactfuse::PointCloudSoA points;
    if (c.point_count > 0) {
      points.x.assign(c.x_m, c.x_m + c.point_count);
      points.y.assign(c.y_m, c.y_m + c.point_count);
      points.z.assign(c.z_m, c.z_m + c.point_count);
    }
    r.points = std::move(points);
    r.points_in_camera_frame = c.points_in_root_frame == 0;
  }
  if (c.has_object) {
    const double* q = c.object_orientation_xyzw;
    r.object = contactfuse::object_pose(
        Eigen::Vector3d(c.object_position_m[0], c.object_position_m[1], c.object_position_m[2]),
        Eigen::Vector4d(q[0], q[1], q[2], q[3]), c.object_mesh != nullptr ? c.object_mesh : "");
  }
  return r;
}

const contactfuse::Frame* frame_at(const cf_pipeline* p, std::size_t frame) {
  return p != nullptr && frame < p->frames.size() ? &p->frames[frame] : nullptr;
}

}  // namespace

extern "C" {

void cf_readings_default(cf_readings* readings) noexcept {
  if (readings == nullptr) return;
  *readings = cf_readings{};
  readings->hand_commanded = readings->hand_actuated = -1;
  readings->object_orientation_xyzw[3] = 1.0;
}

cf_status cf_pipeline_create(const char* robot_dir, const char* config_path, int threads, int events,
                             cf_pipeline** out) noexcept {
  if (out == nullptr) return null_argument("cf_pipeline_create", "out");
  *out = nullptr;
  if (robot_dir == nullptr) return null_argument("cf_pipeline_create", "robot_dir");
  return guarded([&] {
    contactfuse::RunConfig config =
        config_path != nullptr ? contactfuse::load_run_config(config_path) : contactfuse::RunConfig{};
    if (threads != -1) config.generators.threads = config.integrator.threads = threads;  // validated by the pipeline
    if (events != 0) config.integrator.tracking.enabled = true;
    *out = new cf_pipeline{contactfuse::Pipeline::from_folder(robot_dir, std::move(config)), {}, {}, {}};
    return CF_OK;
  });
}

void cf_pipeline_destroy(cf_pipeline* pipeline) noexcept { delete pipeline; }

cf_status cf_pipeline_step(cf_pipeline* pipeline, const cf_readings* readings, size_t* frame_count) noexcept {
  if (frame_count != nullptr) *frame_count = 0;
  if (pipeline == nullptr) return null_argument("cf_pipeline_step", "pipeline");
  if (readings == nullptr) return null_argument("cf_pipeline_step", "readings");
  return guarded([&] {
    contactfuse::PipelineStep step = pipeline->pipeline.step(to_readings(*readings));
    std::string messages;
    for (const std::string& w : step.warnings) messages += "warning: " + w + '\n';
    for (const contactfuse::GeneratorFailure& f : step.failures)
      messages += f.generator + " generator: " + f.message + '\n';
    for (const contactfuse::FusionFailure& f : step.fusion_failures)
      messages += "fusing the " + contactfuse::json_quoted(f.source) +
                  " cloud at t = " + contactfuse::format_number(f.t_s) + " s: " + f.message + '\n';
    pipeline->frames = std::move(step.frames);
    pipeline->messages = std::move(messages);
    if (frame_count != nullptr) *frame_count = pipeline->frames.size();
    return CF_OK;
  });
}

void cf_scene_default(cf_scene* scene) noexcept {
  if (scene == nullptr) return;
  *scene = cf_scene{};
  scene->table = -1;
  scene->table_height_m = scene->table_half_size_m = NAN;
}

cf_status cf_pipeline_set_scene(cf_pipeline* pipeline, const cf_scene* scene) noexcept {
  if (pipeline == nullptr) return null_argument("cf_pipeline_set_scene", "pipeline");
  if (scene == nullptr) return null_argument("cf_pipeline_set_scene", "scene");
  if (scene->replace_boxes != 0 && scene->box_count > 0 && scene->boxes == nullptr)
    return null_argument("cf_pipeline_set_scene", "scene->boxes");
  return guarded([&] {
    contactfuse::SceneUpdate update;
    update.table = optional_flag(scene->table, "cf_scene.table");
    if (!std::isnan(scene->table_height_m)) update.table_height_m = scene->table_height_m;
    if (!std::isnan(scene->table_half_size_m)) update.table_half_size_m = scene->table_half_size_m;
    if (scene->replace_boxes != 0) {
      std::vector<contactfuse::NullBox> boxes(scene->box_count);
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        const double* b = scene->boxes + 6 * i;
        boxes[i].min_m = Eigen::Vector3d(b[0], b[1], b[2]), boxes[i].max_m = Eigen::Vector3d(b[3], b[4], b[5]);
      }
      update.boxes = std::move(boxes);
    }
    pipeline->pipeline.set_scene(update);
    return CF_OK;
  });
}

const char* cf_pipeline_messages(const cf_pipeline* pipeline) noexcept {
  return pipeline != nullptr ? pipeline->messages.c_str() : "";
}

double cf_pipeline_frame_time(const cf_pipeline* pipeline, size_t frame) noexcept {
  const contactfuse::Frame* f = frame_at(pipeline, frame);
  return f != nullptr ? f->t_s : NAN;
}

size_t cf_pipeline_frame_contact_count(const cf_pipeline* pipeline, size_t frame) noexcept {
  const contactfuse::Frame* f = frame_at(pipeline, frame);
  return f != nullptr ? f->contacts.size() : 0;
}

cf_status cf_pipeline_frame_contact(const cf_pipeline* pipeline, size_t frame, size_t i, cf_contact* out) noexcept {
  if (pipeline == nullptr) return null_argument("cf_pipeline_frame_contact", "pipeline");
  if (out == nullptr) return null_argument("cf_pipeline_frame_contact", "out");
  const contactfuse::Frame* f = frame_at(pipeline, frame);
  if (f == nullptr) return out_of_range("cf_pipeline_frame_contact", "frame", frame, pipeline->frames.size());
  if (i >= f->contacts.size()) return out_of_range("cf_pipeline_frame_contact", "contact", i, f->contacts.size());
  fill_contact(f->contacts[i], *out);
  return CF_OK;
}

const char* cf_pipeline_frame_contact_source(const cf_pipeline* pipeline, size_t frame, size_t contact,
                                             size_t k) noexcept {
  const contactfuse::Frame* f = frame_at(pipeline, frame);
  if (f == nullptr || contact >= f->contacts.size()) return nullptr;
  const auto& sources = f->contacts[contact].sources;
  return k < sources.size() ? sources[k].c_str() : nullptr;
}

size_t cf_pipeline_frame_event_count(const cf_pipeline* pipeline, size_t frame) noexcept {
  const contactfuse::Frame* f = frame_at(pipeline, frame);
  return f != nullptr ? f->events.size() : 0;
}

cf_status cf_pipeline_frame_event(const cf_pipeline* pipeline, size_t frame, size_t i, cf_event* out) noexcept {
  if (pipeline == nullptr) return null_argument("cf_pipeline_frame_event", "pipeline");
  if (out == nullptr) return null_argument("cf_pipeline_frame_event", "out");
  const contactfuse::Frame* f = frame_at(pipeline, frame);
  if (f == nullptr) return out_of_range("cf_pipeline_frame_event", "frame", frame, pipeline->frames.size());
  if (i >= f->events.size()) return out_of_range("cf_pipeline_frame_event", "event", i, f->events.size());
  fill_event(f->events[i], *out);
  return CF_OK;
}

const char* cf_pipeline_frame_event_source(const cf_pipeline* pipeline, size_t frame, size_t event, size_t k) noexcept {
  const contactfuse::Frame* f = frame_at(pipeline, frame);
  if (f == nullptr || event >= f->events.size()) return nullptr;
  const auto& sources = f->events[event].sources;
  return k < sources.size() ? sources[k].c_str() : nullptr;
}

cf_status cf_pipeline_frame_json(cf_pipeline* pipeline, size_t frame, const char** text, size_t* length) noexcept {
  if (pipeline == nullptr) return null_argument("cf_pipeline_frame_json", "pipeline");
  if (text == nullptr) return null_argument("cf_pipeline_frame_json", "text");
  const contactfuse::Frame* f = frame_at(pipeline, frame);
  if (f == nullptr) return out_of_range("cf_pipeline_frame_json", "frame", frame, pipeline->frames.size());
  return guarded([&] {
    pipeline->json.clear();
    contactfuse::append_frame_json(pipeline->json, *f, pipeline->pipeline.config().integrator.tracking.enabled);
    *text = pipeline->json.c_str();
    if (length != nullptr) *length = pipeline->json.size();
    return CF_OK;
  });
}

}  // extern "C"
