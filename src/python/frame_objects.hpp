// Frames as plain Python objects (types.SimpleNamespace), the same in both modules of the package:
// .t, .contacts (.position, .sigma, .mass, .likelihood, .voxels, .sources, .force, .id), .events
// (.event, .id, .position, .likelihood, .sources), .contacts_dropped (the contacts past max_contacts
// left out) and .json, the line `contactfuse fuse` writes.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "contactfuse/core/types.hpp"
#include "io/frame_writer.hpp"

namespace contactfuse::python {

namespace py = pybind11;

inline py::array_t<double> vector3(const Eigen::Vector3d& v) {
  py::array_t<double> out(3);
  auto m = out.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < 3; ++k) m(k) = v[static_cast<int>(k)];
  return out;
}

inline py::object to_python(const Frame& frame, bool with_events) {
  const py::object record = py::module_::import("types").attr("SimpleNamespace");  // once a frame
  py::list contacts, events;
  for (const Contact& c : frame.contacts) {
    py::dict d;
    d["position"] = vector3(c.position_m);
    d["sigma"] = c.sigma_m, d["mass"] = c.mass, d["likelihood"] = c.likelihood, d["voxels"] = c.voxels;
    d["sources"] = c.sources;
    d["force"] = c.has_force ? py::object(vector3(c.force_n)) : py::object(py::none());
    d["id"] = c.id >= 0 ? py::object(py::int_(c.id)) : py::object(py::none());
    contacts.append(record(**d));
  }
  for (const ContactEvent& e : frame.events) {
    py::dict d;
    d["event"] = to_string(e.event), d["id"] = e.id, d["position"] = vector3(e.position_m);
    d["likelihood"] = e.likelihood, d["sources"] = e.sources;
    events.append(record(**d));
  }
  std::string json;
  append_frame_json(json, frame, with_events);
  py::dict d;
  d["t"] = frame.t_s, d["contacts"] = contacts, d["events"] = events, d["json"] = json;
  d["contacts_dropped"] = frame.contacts_dropped;  // past max_contacts, the least massive
  return record(**d);
}

}  // namespace contactfuse::python
