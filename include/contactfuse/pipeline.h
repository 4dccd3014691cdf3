/* contactfuse — the sensor-level C API: the whole method online, one sensor frame a step, for a
 * robot's control loop in C or through a foreign-function interface (libcontactfuse_pipeline.so).
 *
 *   cf_pipeline* p;   cf_pipeline_create("data/robot", "run.yml", -1, 0, &p);    robot folder, run config
 *   cf_readings r;    cf_readings_default(&r);                                   nothing given
 *   r.t_s = 12.34;    r.joint_count = n, r.joint_names = names, r.joint_values = q;
 *   r.has_wrench = 1; r.force_n[2] = -2.0;                                       the wrist's wrench
 *   size_t frames;    cf_pipeline_step(p, &r, &frames);                          0, 1 or more frames
 *   for (i < frames)  cf_pipeline_frame_contact(p, i, k, &contact), cf_pipeline_frame_json(p, i, ...)
 *   cf_pipeline_destroy(p);
 *
 * A step is one sensor frame (the records of one "t" in a sensor log, docs/sensor_log.md). Joint
 * values and the hand flags hold until given again; the wrench, tactile pads, points and object pose
 * belong to their step. Times must increase. Over a sensor log the steps' frames are what
 * `contactfuse run` writes (C++: streams/pipeline.hpp; Python: contactfuse.Pipeline).
 *
 * libcontactfuse_pipeline.so holds the whole C API of contactfuse.h as well, with the generators and
 * robot models (PCL, Embree, Assimp): link it instead of libcontactfuse.so, which fuses clouds only
 * and loads none of those. Errors, ownership and thread-safety are contactfuse.h's: a status from
 * every call that can fail, cf_last_error() for the message, a failing step changes nothing, the
 * readings' arrays are only read during the call, and what the library returns (frames, JSON text,
 * source names, messages) stays valid until the next cf_pipeline_step or cf_pipeline_destroy.
 */
#ifndef CONTACTFUSE_PIPELINE_H
#define CONTACTFUSE_PIPELINE_H

#include "contactfuse/contactfuse.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One pad's taxels, row-major: values[i * cols + j] for taxel (i, j); rows x cols of sensors.yml. */
typedef struct cf_tactile {
  const char* pad; /* the pad's id in sensors.yml */
  size_t size;
  const double* values; /* finite, >= 0, in the pad's units */
} cf_tactile;

/* One step's readings. Fill with cf_readings_default() first (nothing given), then set what the
 * step has; the struct grows between minor versions while the major version is 0. */
typedef struct cf_readings {
  double t_s; /* [s], finite, after the previous step's */
  size_t joint_count; /* 0: no joint state this step (the last one holds) */
  const char* const* joint_names;
  const double* joint_values; /* [rad] or [m] */
  int hand_commanded, hand_actuated; /* 1 or 0; -1: unchanged (default) */
  int has_wrench;
  double force_n[3], torque_nm[3]; /* in the force-torque sensor's frame */
  size_t tactile_count;
  const cf_tactile* tactile; /* at most one reading a pad */
  int has_points; /* 1: x_m, y_m, z_m hold point_count segmented object points */
  int points_in_root_frame; /* 0: in the depth camera's optical frame (default); 1: root frame */
  size_t point_count;
  const double* x_m;
  const double* y_m;
  const double* z_m;
  int has_object; /* 1: the perceived object pose below */
  const char* object_mesh; /* its OBJ file, or NULL (then the run config's simulator mesh) */
  double object_position_m[3];
  double object_orientation_xyzw[4]; /* unit quaternion (norm within 0.01 of 1) */
} cf_readings;

/* A sensor log's `scene` record (docs/sensor_log.md): what the range generator's occlusion rays stop
 * at. Fill with cf_scene_default() first (nothing changes), then set what the scene gives. */
typedef struct cf_scene {
  int table; /* 1 a table plane, 0 none; -1: unchanged (default) */
  double table_height_m; /* its z in the root frame; NaN: unchanged (default) */
  double table_half_size_m; /* > 0; NaN: unchanged (default) */
  int replace_boxes; /* 1: the static boxes become boxes[0, box_count); 0: unchanged (default) */
  size_t box_count;
  const double* boxes; /* 6 a box: min x, y, z, then max x, y, z [m], root frame, min < max */
} cf_scene;

typedef struct cf_pipeline cf_pipeline;

CF_API void cf_readings_default(cf_readings* readings) CF_NOEXCEPT;
/* robot_dir: robot.urdf, spheres.yml, sensors.yml (as `run --robot`); config_path: a run config, or
 * NULL for the defaults; threads: -1 = the config's, else the worker threads (0 = all cores);
 * events: 1 = frames carry contact ids and events (`run --events`). */
CF_API cf_status cf_pipeline_create(const char* robot_dir, const char* config_path, int threads, int events,
                                    cf_pipeline** out) CF_NOEXCEPT;
CF_API void cf_pipeline_destroy(cf_pipeline* pipeline) CF_NOEXCEPT;
/* One step; *frame_count (may be NULL) = the frames it completed. CF_INVALID_INPUT: the readings
 * cannot be a step (time not increasing, NaN, an unknown pad...), nothing changed. A generator that
 * could not use its input, or a cloud that could not be fused, is not a failure of the step: it is
 * in cf_pipeline_messages(). */
CF_API cf_status cf_pipeline_step(cf_pipeline* pipeline, const cf_readings* readings, size_t* frame_count) CF_NOEXCEPT;
/* The scene, before the range generator's first view (its first step with points). CF_INVALID_INPUT:
 * after that view, or a bad value (NaN height with table 1 is fine: unchanged); nothing changed. */
CF_API void cf_scene_default(cf_scene* scene) CF_NOEXCEPT;
CF_API cf_status cf_pipeline_set_scene(cf_pipeline* pipeline, const cf_scene* scene) CF_NOEXCEPT;
/* The last step's warnings and failures, one a line ("" when none), e.g.
 * "tactile generator: ..." or "fusing the \"range\" cloud at t = 0.3 s: ...". */
CF_API const char* cf_pipeline_messages(const cf_pipeline* pipeline) CF_NOEXCEPT;

/* The last step's frames, frame < its frame_count. */
CF_API double cf_pipeline_frame_time(const cf_pipeline* pipeline, size_t frame) CF_NOEXCEPT;
CF_API size_t cf_pipeline_frame_contact_count(const cf_pipeline* pipeline, size_t frame) CF_NOEXCEPT;
CF_API cf_status cf_pipeline_frame_contact(const cf_pipeline* pipeline, size_t frame, size_t i,
                                           cf_contact* out) CF_NOEXCEPT;
CF_API const char* cf_pipeline_frame_contact_source(const cf_pipeline* pipeline, size_t frame, size_t contact,
                                                    size_t k) CF_NOEXCEPT;
CF_API size_t cf_pipeline_frame_event_count(const cf_pipeline* pipeline, size_t frame) CF_NOEXCEPT;
CF_API cf_status cf_pipeline_frame_event(const cf_pipeline* pipeline, size_t frame, size_t i,
                                         cf_event* out) CF_NOEXCEPT;
CF_API const char* cf_pipeline_frame_event_source(const cf_pipeline* pipeline, size_t frame, size_t event,
                                                  size_t k) CF_NOEXCEPT;
/* The frame as the line `contactfuse run` writes (newline included), events when the pipeline tracks. */
CF_API cf_status cf_pipeline_frame_json(cf_pipeline* pipeline, size_t frame, const char** text,
                                        size_t* length) CF_NOEXCEPT;

#ifdef __cplusplus
}
#endif

#endif /* CONTACTFUSE_PIPELINE_H */
