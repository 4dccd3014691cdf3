// The C API (include/contactfuse/contactfuse.h) over the C++ library: every entry point catches
// everything, maps it to a cf_status and keeps the message for cf_last_error(). Only cf_* symbols are
// exported from libcontactfuse.so (src/capi/exports.map).
#include "contactfuse/contactfuse.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/core/integrator.hpp"
#include "contactfuse/streams/fuse_stream.hpp"
#include "io/frame_writer.hpp"
#include "io/fuse_log_reader.hpp"
#include "capi/capi_support.hpp"

struct cf_integrator {
  contactfuse::Integrator integrator;
  contactfuse::Frame frame;  // the current frame
  std::string json;  // cf_frame_json's text
};

struct cf_log {
  std::string path;
  contactfuse::FuseLogReader reader;
  contactfuse::FuseRecordView record;  // a .cfl log's cloud: the columns of its chunk as read, not a copy
  std::string source;  // the record's source, NUL-terminated for C
  std::vector<const char*> source_names;
  explicit cf_log(const char* p) : path(p), reader(path, contactfuse::kDefaultMaxRecordBytes) {}
};

namespace {

using namespace contactfuse::capi;

/// The caller's arrays as they are: nothing is copied before fusion.
contactfuse::HypothesisCloudView to_cloud(const cf_cloud& c) {
  using contactfuse::HypothesisType;
  if (c.source == nullptr) throw contactfuse::InputError("cloud source is NULL");
  int type;  // read as the int a C caller stored: values outside the enum are not enumerators in C++
  std::memcpy(&type, &c.type, sizeof type);
  if (type != CF_REGULAR && type != CF_SUPPORT && type != CF_NULL)
    throw contactfuse::InputError("cloud type " + std::to_string(type) + " is not regular, support or null");
  if (c.size > 0 && (c.x_m == nullptr || c.y_m == nullptr || c.z_m == nullptr || c.likelihood == nullptr))
    throw contactfuse::InputError("cloud of " + std::to_string(c.size) +
                                  " points has a NULL coordinate or likelihood array");
  const int forces = (c.fx_n != nullptr) + (c.fy_n != nullptr) + (c.fz_n != nullptr);
  if (forces != 0 && forces != 3) throw contactfuse::InputError("cloud force arrays: give all of fx, fy, fz or none");
  contactfuse::HypothesisCloudView cloud;
  cloud.source = c.source;
  cloud.t_s = c.t_s;
  cloud.type = type == CF_REGULAR   ? HypothesisType::kRegular
               : type == CF_SUPPORT ? HypothesisType::kSupport
                                    : HypothesisType::kNull;
  cloud.replace = c.replace != 0;
  if (c.size > 0) {
    cloud.x_m = {c.x_m, c.size}, cloud.y_m = {c.y_m, c.size}, cloud.z_m = {c.z_m, c.size};
    cloud.likelihood = {c.likelihood, c.size};
    if (forces == 3) cloud.fx_n = {c.fx_n, c.size}, cloud.fy_n = {c.fy_n, c.size}, cloud.fz_n = {c.fz_n, c.size};
  }
  return cloud;
}

}  // namespace

extern "C" {

const char* cf_version(void) noexcept { return CONTACTFUSE_VERSION; }

const char* cf_last_error(void) noexcept { return g_last_error.c_str(); }

void cf_config_default(cf_config* config) noexcept {
  if (config == nullptr) return;
  const contactfuse::IntegratorConfig d;
  config->voxel_size_m = d.voxel_size_m;
  config->timeout_s = d.timeout_s;
  config->method = CF_CLUSTER;
  config->threshold = 0.0;
  config->tracking = d.tracking.enabled ? 1 : 0;
  config->track_radius_m = d.tracking.track_radius_m;
  config->end_after_frames = d.tracking.end_after_frames;
  config->move_threshold_m = d.tracking.move_threshold_m;
  config->threads = d.threads;
  config->max_cloud_points = d.limits.max_cloud_points;
  config->max_voxels = d.limits.max_voxels;
  config->max_contacts = d.condensation.max_contacts;
}

cf_status cf_integrator_create(const cf_config* config, cf_integrator** out) noexcept {
  if (out == nullptr) return null_argument("cf_integrator_create", "out");
  *out = nullptr;
  return guarded([&] {
    contactfuse::IntegratorConfig c;
    if (config != nullptr) {
      using contactfuse::CondensationMethod;
      int method;  // as the int a C caller stored (see to_cloud)
      std::memcpy(&method, &config->method, sizeof method);
      if (method != CF_CLUSTER && method != CF_CENTROID && method != CF_THRESHOLD)
        throw contactfuse::InputError("condensation method " + std::to_string(method) + " is unknown");
      c.voxel_size_m = config->voxel_size_m;
      c.timeout_s = config->timeout_s;
      c.condensation.method = method == CF_CLUSTER    ? CondensationMethod::kCluster
                              : method == CF_CENTROID ? CondensationMethod::kCentroid
                                                      : CondensationMethod::kThreshold;
      if (config->threshold != 0.0) c.condensation.threshold = config->threshold;  // validated below
      c.tracking.enabled = config->tracking != 0;
      c.tracking.track_radius_m = config->track_radius_m;
      c.tracking.end_after_frames = config->end_after_frames;
      c.tracking.move_threshold_m = config->move_threshold_m;
      c.threads = config->threads;
      c.limits.max_cloud_points = config->max_cloud_points;
      c.limits.max_voxels = config->max_voxels;
      c.condensation.max_contacts = config->max_contacts;
    }
    *out = new cf_integrator{contactfuse::Integrator(c), {}, {}};  // the constructor validates c
    return CF_OK;
  });
}

void cf_integrator_destroy(cf_integrator* integrator) noexcept { delete integrator; }

cf_status cf_declare_sources(cf_integrator* integrator, const char* const* names, size_t count) noexcept {
  if (integrator == nullptr) return null_argument("cf_declare_sources", "integrator");
  if (names == nullptr && count > 0) return null_argument("cf_declare_sources", "names");
  return guarded([&] {
    std::vector<std::string> sources;
    for (size_t i = 0; i < count; ++i) {
      if (names[i] == nullptr) throw contactfuse::InputError("source name " + std::to_string(i) + " is NULL");
      sources.emplace_back(names[i]);
    }
    integrator->integrator.declare_sources(sources);
    return CF_OK;
  });
}

cf_status cf_add_cloud(cf_integrator* integrator, const cf_cloud* cloud, int* frame_ready) noexcept {
  if (frame_ready != nullptr) *frame_ready = 0;
  if (integrator == nullptr) return null_argument("cf_add_cloud", "integrator");
  if (cloud == nullptr) return null_argument("cf_add_cloud", "cloud");
  return guarded([&] {
    const contactfuse::HypothesisCloudView c = to_cloud(*cloud);
    if (std::optional<contactfuse::Frame> frame = integrator->integrator.add_cloud(c)) {
      integrator->frame = std::move(*frame);
      if (frame_ready != nullptr) *frame_ready = 1;
    }
    return CF_OK;
  });
}

cf_status cf_detach(cf_integrator* integrator, const char* source, double t_s) noexcept {
  if (integrator == nullptr) return null_argument("cf_detach", "integrator");
  if (source == nullptr) return null_argument("cf_detach", "source");
  return guarded([&] {
    integrator->integrator.detach(source, t_s);
    return CF_OK;
  });
}

cf_status cf_take_frame(cf_integrator* integrator) noexcept {
  if (integrator == nullptr) return null_argument("cf_take_frame", "integrator");
  return guarded([&] {
    integrator->frame = integrator->integrator.take_frame();
    return CF_OK;
  });
}

double cf_frame_time(const cf_integrator* integrator) noexcept {
  return integrator != nullptr ? integrator->frame.t_s : NAN;
}

size_t cf_frame_contact_count(const cf_integrator* integrator) noexcept {
  return integrator != nullptr ? integrator->frame.contacts.size() : 0;
}

size_t cf_frame_contacts_dropped(const cf_integrator* integrator) noexcept {
  return integrator != nullptr ? integrator->frame.contacts_dropped : 0;
}

cf_status cf_frame_contact(const cf_integrator* integrator, size_t i, cf_contact* out) noexcept {
  if (integrator == nullptr) return null_argument("cf_frame_contact", "integrator");
  if (out == nullptr) return null_argument("cf_frame_contact", "out");
  const auto& contacts = integrator->frame.contacts;
  if (i >= contacts.size()) return out_of_range("cf_frame_contact", "contact", i, contacts.size());
  fill_contact(contacts[i], *out);
  return CF_OK;
}

const char* cf_frame_contact_source(const cf_integrator* integrator, size_t contact, size_t k) noexcept {
  if (integrator == nullptr || contact >= integrator->frame.contacts.size()) return nullptr;
  const auto& sources = integrator->frame.contacts[contact].sources;
  return k < sources.size() ? sources[k].c_str() : nullptr;
}

size_t cf_frame_event_count(const cf_integrator* integrator) noexcept {
  return integrator != nullptr ? integrator->frame.events.size() : 0;
}

cf_status cf_frame_event(const cf_integrator* integrator, size_t i, cf_event* out) noexcept {
  if (integrator == nullptr) return null_argument("cf_frame_event", "integrator");
  if (out == nullptr) return null_argument("cf_frame_event", "out");
  const auto& events = integrator->frame.events;
  if (i >= events.size()) return out_of_range("cf_frame_event", "event", i, events.size());
  fill_event(events[i], *out);
  return CF_OK;
}

const char* cf_frame_event_source(const cf_integrator* integrator, size_t event, size_t k) noexcept {
  if (integrator == nullptr || event >= integrator->frame.events.size()) return nullptr;
  const auto& sources = integrator->frame.events[event].sources;
  return k < sources.size() ? sources[k].c_str() : nullptr;
}

cf_status cf_frame_json(cf_integrator* integrator, int with_events, const char** text, size_t* length) noexcept {
  if (integrator == nullptr) return null_argument("cf_frame_json", "integrator");
  if (text == nullptr) return null_argument("cf_frame_json", "text");
  return guarded([&] {
    integrator->json.clear();
    contactfuse::append_frame_json(integrator->json, integrator->frame, with_events != 0);
    *text = integrator->json.c_str();
    if (length != nullptr) *length = integrator->json.size();
    return CF_OK;
  });
}

cf_status cf_log_open(const char* path, cf_log** out) noexcept {
  if (out == nullptr) return null_argument("cf_log_open", "out");
  *out = nullptr;
  if (path == nullptr) return null_argument("cf_log_open", "path");
  return guarded([&] {
    try {
      *out = new cf_log(path);
    } catch (const contactfuse::FuseLogReader::ReadError& e) {
      return fail(CF_IO_ERROR, e.what());
    }
    return CF_OK;
  });
}

void cf_log_close(cf_log* log) noexcept { delete log; }

cf_status cf_log_next(cf_log* log, cf_record* record, int* has_record) noexcept {
  if (has_record != nullptr) *has_record = 0;
  if (log == nullptr) return null_argument("cf_log_next", "log");
  if (record == nullptr) return null_argument("cf_log_next", "record");
  if (has_record == nullptr) return null_argument("cf_log_next", "has_record");
  return guarded([&] {
    bool got = false;
    try {
      got = log->reader.next(log->record);  // InputError for a bad record: guarded() says so, and it is skipped
    } catch (const contactfuse::FuseLogReader::ReadError& e) {
      return fail(CF_IO_ERROR, e.what());
    } catch (const std::bad_alloc&) {  // skipped like a malformed record, with its place
      return fail(CF_OUT_OF_MEMORY, log->path, ":", std::to_string(log->reader.line()), ": out of memory");
    }
    if (!got) return CF_OK;  // the end
    // Only the kind's own fields: the parser leaves the other kinds' fields of its last record.
    const contactfuse::FuseRecordView& r = log->record;
    *record = cf_record{};
    record->line = log->reader.line();
    log->source_names.clear();
    switch (r.kind) {
      case contactfuse::FuseRecord::Kind::kHeader:
        record->kind = CF_RECORD_HEADER;
        for (const std::string& name : r.sources) log->source_names.push_back(name.c_str());
        record->source_count = log->source_names.size();
        record->sources = log->source_names.data();
        break;
      case contactfuse::FuseRecord::Kind::kDetach:
        record->kind = CF_RECORD_DETACH;
        log->source.assign(r.cloud.source);
        record->cloud.source = log->source.c_str();
        record->cloud.t_s = r.cloud.t_s;
        break;
      case contactfuse::FuseRecord::Kind::kCloud: {
        record->kind = CF_RECORD_CLOUD;
        cf_cloud& c = record->cloud;
        log->source.assign(r.cloud.source);
        c.source = log->source.c_str();
        c.t_s = r.cloud.t_s;
        c.type = r.cloud.type == contactfuse::HypothesisType::kRegular   ? CF_REGULAR
                 : r.cloud.type == contactfuse::HypothesisType::kSupport ? CF_SUPPORT
                                                                         : CF_NULL;
        c.replace = r.cloud.replace ? 1 : 0;
        c.size = r.cloud.size();
        c.x_m = r.cloud.x_m.data(), c.y_m = r.cloud.y_m.data(), c.z_m = r.cloud.z_m.data();
        c.likelihood = r.cloud.likelihood.data();
        if (r.cloud.has_force())
          c.fx_n = r.cloud.fx_n.data(), c.fy_n = r.cloud.fy_n.data(), c.fz_n = r.cloud.fz_n.data();
        break;
      }
    }
    *has_record = 1;
    return CF_OK;
  });
}

}  // extern "C"
