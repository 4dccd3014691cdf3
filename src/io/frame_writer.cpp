#include "io/frame_writer.hpp"

#include <bit>
#include <cstdint>
#include <span>

#include <algorithm>

#include "util/text_format.hpp"

namespace contactfuse {
namespace {

void append_vector(std::string& out, const Eigen::Vector3d& v) { append_triple(out, v.x(), v.y(), v.z()); }

}  // namespace

void append_frame_json(std::string& out, const Frame& frame, bool with_events) {
  out += "{\"t\":";
  append_number(out, frame.t_s);
  out += ",\"contacts\":[";
  for (std::size_t i = 0; i < frame.contacts.size(); ++i) {
    const Contact& c = frame.contacts[i];
    if (i > 0) out += ',';
    out += "{\"position\":";
    append_vector(out, c.position_m);
    out += ",\"sigma\":";
    append_number(out, c.sigma_m);
    out += ",\"mass\":";
    append_number(out, c.mass);
    out += ",\"likelihood\":";
    append_number(out, c.likelihood);
    out += ",\"voxels\":";
    out += std::to_string(c.voxels);
    out += ",\"sources\":[";
    for (std::size_t s = 0; s < c.sources.size(); ++s) {
      if (s > 0) out += ',';
      append_json_string(out, c.sources[s]);
    }
    out += ']';
    if (c.has_force) {
      out += ",\"force\":";
      append_vector(out, c.force_n);
    }
    if (c.id >= 0) out += ",\"id\":" + std::to_string(c.id);
    out += '}';
  }
  out += ']';
  if (frame.contacts_dropped > 0) out += ",\"contacts_dropped\":" + std::to_string(frame.contacts_dropped);
  if (with_events) {
    out += ",\"events\":[";
    for (std::size_t i = 0; i < frame.events.size(); ++i) {
      const ContactEvent& e = frame.events[i];
      if (i > 0) out += ',';
      out += "{\"event\":\"";
      out += to_string(e.event);
      out += "\",\"id\":" + std::to_string(e.id) + ",\"position\":";
      append_vector(out, e.position_m);
      out += ",\"likelihood\":";
      append_number(out, e.likelihood);
      out += ",\"sources\":[";
      for (std::size_t s = 0; s < e.sources.size(); ++s) {
        if (s > 0) out += ',';
        append_json_string(out, e.sources[s]);
      }
      out += "]}";
    }
    out += ']';
  }
  out += "}\n";
}

void append_cloud_json(std::string& out, const HypothesisCloudView& cloud) {
  const auto triples = [&out](std::span<const double> a, std::span<const double> b, std::span<const double> c) {
    out += '[';
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (i > 0) out += ',';
      out += '[';
      append_log_number(out, a[i]);
      out += ',';
      append_log_number(out, b[i]);
      out += ',';
      append_log_number(out, c[i]);
      out += ']';
    }
    out += ']';
  };
  out += "{\"t\":";
  append_log_number(out, cloud.t_s);
  out += ",\"source\":";
  append_json_string(out, std::string(cloud.source));
  out += ",\"type\":\"";
  out += to_string(cloud.type);
  out += "\",\"points\":";
  triples(cloud.x_m, cloud.y_m, cloud.z_m);
  out += ",\"likelihood\":";
  const std::span<const double> p = cloud.likelihood;
  // Shared only when bit for bit the same (0 and -0 are not), so that reading it back is lossless,
  // and within [0, 1]: a reader refuses a single likelihood outside it (an array is checked later).
  const bool shared = !p.empty() && p[0] >= 0.0 && p[0] <= 1.0 && std::all_of(p.begin(), p.end(), [&](double v) {
    return std::bit_cast<std::uint64_t>(v) == std::bit_cast<std::uint64_t>(p[0]);
  });
  if (shared) {
    append_log_number(out, p[0]);
  } else {
    out += '[';
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (i > 0) out += ',';
      append_log_number(out, p[i]);
    }
    out += ']';
  }
  if (cloud.has_force()) {
    out += ",\"force\":";
    triples(cloud.fx_n, cloud.fy_n, cloud.fz_n);
  }
  if (cloud.replace) out += ",\"replace\":true";
  out += "}\n";
}

void append_sources_json(std::string& out, const std::vector<std::string>& sources) {
  out += "{\"sources\":[";
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (i > 0) out += ',';
    append_json_string(out, sources[i]);
  }
  out += "]}\n";
}

void append_detach_json(std::string& out, std::string_view source, double t_s) {
  out += "{\"t\":";
  append_log_number(out, t_s);
  out += ",\"source\":";
  append_json_string(out, std::string(source));
  out += ",\"detach\":true}\n";
}

}  // namespace contactfuse
