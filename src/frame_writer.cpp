#include "frame_writer.hpp"

#include "text_format.hpp"

namespace contactfuse {
namespace {

void append_vector(std::string& out, const Eigen::Vector3d& v) {
  out += '[';
  append_number(out, v.x());
  out += ',';
  append_number(out, v.y());
  out += ',';
  append_number(out, v.z());
  out += ']';
}

}  // namespace

void append_frame_json(std::string& out, const Frame& frame) {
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
    out += '}';
  }
  out += "]}\n";
}

}  // namespace contactfuse
