// The `contactfuse` Python module (pybind11): the integrator, frames as plain Python objects, and a
// reader for `fuse` logs. Errors are Python exceptions carrying the message the CLI prints.
//
//   import contactfuse as cf
//   fuser = cf.Integrator(voxel=0.005, timeout=1.0, method="cluster", events=False, threads=0)
//   frame = fuser.add_cloud("tactile", 0.25, points, likelihood)   # points (N, 3), likelihood (N,) or a float
//   if frame: [(c.position, c.mass) for c in frame.contacts]
//   for record in cf.read_log("clouds.jsonl"): ...
//
// The heavy calls (add_cloud, detach, take_frame, a log's next record) run with the GIL released, so
// other Python threads go on meanwhile; one Integrator must still be used by one thread at a time.
// A cloud's arrays are copied once, into the cloud's structure of arrays (points arrive interleaved).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/core/integrator.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/streams/fuse_stream.hpp"
#include "contactfuse/streams/generate_stream.hpp"
#include "io/frame_writer.hpp"
#include "io/fuse_log_reader.hpp"

namespace py = pybind11;
using namespace contactfuse;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> vector3(const Eigen::Vector3d& v) {
  py::array_t<double> out(3);
  auto m = out.mutable_unchecked<1>();
  for (py::ssize_t k = 0; k < 3; ++k) m(k) = v[static_cast<int>(k)];
  return out;
}

py::object to_python(const Frame& frame, bool with_events) {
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
  return record(**d);
}

/// The cloud from numpy: points (N, 3); likelihood (N,) or one value for all; force (N, 3) or None.
HypothesisCloud make_cloud(const std::string& source, double t_s, const Array& points, const py::object& likelihood,
                           const std::string& type, const py::object& force, bool replace) {
  HypothesisCloud c;
  c.source = source;
  c.t_s = t_s;
  c.replace = replace;
  if (!parse_hypothesis_type(type, c.type)) throw InputError("type \"" + type + "\" is not regular, support or null");
  if (points.ndim() != 2 || points.shape(1) != 3)
    throw InputError("points must be an array of shape (N, 3), got " + std::to_string(points.ndim()) + " dimensions");
  const auto n = static_cast<std::size_t>(points.shape(0));
  auto p = points.unchecked<2>();
  c.reserve(n);
  c.x_m.resize(n), c.y_m.resize(n), c.z_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    c.x_m[i] = p(k, 0), c.y_m[i] = p(k, 1), c.z_m[i] = p(k, 2);
  }
  if (py::isinstance<py::float_>(likelihood) || py::isinstance<py::int_>(likelihood)) {
    c.likelihood.assign(n, likelihood.cast<double>());
  } else {
    const Array l = likelihood.cast<Array>();
    if (l.ndim() != 1 || static_cast<std::size_t>(l.shape(0)) != n)
      throw InputError("likelihood has " + std::to_string(l.ndim() == 1 ? l.shape(0) : -1) + " values for " + std::to_string(n) + " points");
    c.likelihood.assign(l.data(), l.data() + n);
  }
  if (!force.is_none()) {
    const Array f = force.cast<Array>();
    if (f.ndim() != 2 || f.shape(1) != 3 || static_cast<std::size_t>(f.shape(0)) != n)
      throw InputError("force must be an array of shape (" + std::to_string(n) + ", 3), one vector a point");
    auto fv = f.unchecked<2>();
    c.fx_n.resize(n), c.fy_n.resize(n), c.fz_n.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = static_cast<py::ssize_t>(i);
      c.fx_n[i] = fv(k, 0), c.fy_n[i] = fv(k, 1), c.fz_n[i] = fv(k, 2);
    }
  }
  return c;
}

py::array_t<double> points_of(const HypothesisCloud& c) {
  py::array_t<double> out({static_cast<py::ssize_t>(c.size()), py::ssize_t{3}});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    m(k, 0) = c.x_m[i], m(k, 1) = c.y_m[i], m(k, 2) = c.z_m[i];
  }
  return out;
}

class PyIntegrator {
 public:
  PyIntegrator(double voxel, double timeout, const std::string& method, std::optional<double> threshold, bool events,
               int threads)
      : integrator_(config(voxel, timeout, method, threshold, events, threads)) {}

  void declare_sources(const std::vector<std::string>& sources) { integrator_.declare_sources(sources); }

  py::object add_cloud(const std::string& source, double t, const Array& points, const py::object& likelihood,
                       const std::string& type, const py::object& force, bool replace) {
    const HypothesisCloud cloud = make_cloud(source, t, points, likelihood, type, force, replace);
    std::optional<Frame> frame;
    {
      py::gil_scoped_release release;
      frame = integrator_.add_cloud(cloud);
    }
    return frame ? to_python(*frame, events()) : py::object(py::none());
  }

  void detach(const std::string& source, double t) {
    py::gil_scoped_release release;
    integrator_.detach(source, t);
  }

  py::object take_frame() {
    Frame frame;
    {
      py::gil_scoped_release release;
      frame = integrator_.take_frame();
    }
    return to_python(frame, events());
  }

  bool events() const { return integrator_.config().tracking.enabled; }
  double now() const { return integrator_.now_s(); }
  std::size_t voxel_count() const { return integrator_.space().voxel_count(); }

 private:
  static IntegratorConfig config(double voxel, double timeout, const std::string& method, std::optional<double> threshold,
                                 bool events, int threads) {
    IntegratorConfig c;
    c.voxel_size_m = voxel;
    c.timeout_s = timeout;
    if (!parse_condensation_method(method, c.condensation.method))
      throw InputError("method \"" + method + "\" is not cluster, centroid or threshold");
    c.condensation.threshold = threshold;
    c.tracking.enabled = events;
    c.threads = threads;
    return c;
  }
  Integrator integrator_;
};

/// A `fuse` log, record by record (io/fuse_log_reader): a malformed record raises
/// InputError("PATH:LINE: reason") and the iteration can go on after it; a file that cannot be read
/// raises OSError.
class LogReader {
 public:
  explicit LogReader(const std::string& path) : reader_(open(path)) {}

  py::object next() {
    FuseRecord& r = record_;
    bool got = false;
    try {
      py::gil_scoped_release release;
      got = reader_->next(r);
    } catch (const FuseLogReader::ReadError& e) {
      throw os_error(e);
    }
    if (!got) throw py::stop_iteration();
    py::dict d;
    d["line"] = reader_->line();
    switch (r.kind) {
      case FuseRecord::Kind::kHeader:
        d["kind"] = "header", d["sources"] = r.sources;
        break;
      case FuseRecord::Kind::kDetach:
        d["kind"] = "detach", d["source"] = r.cloud.source, d["t"] = r.cloud.t_s;
        break;
      case FuseRecord::Kind::kCloud: {
        d["kind"] = "cloud", d["source"] = r.cloud.source, d["t"] = r.cloud.t_s;
        d["type"] = to_string(r.cloud.type), d["replace"] = r.cloud.replace;
        d["points"] = points_of(r.cloud);
        d["likelihood"] = py::array_t<double>(static_cast<py::ssize_t>(r.cloud.size()), r.cloud.likelihood.data());
        if (r.cloud.has_force()) {
          py::array_t<double> f({static_cast<py::ssize_t>(r.cloud.size()), py::ssize_t{3}});
          auto m = f.mutable_unchecked<2>();
          for (std::size_t i = 0; i < r.cloud.size(); ++i) {
            const auto k = static_cast<py::ssize_t>(i);
            m(k, 0) = r.cloud.fx_n[i], m(k, 1) = r.cloud.fy_n[i], m(k, 2) = r.cloud.fz_n[i];
          }
          d["force"] = f;
        } else {
          d["force"] = py::none();
        }
        break;
      }
    }
    return py::module_::import("types").attr("SimpleNamespace")(**d);
  }

 private:
  static py::error_already_set os_error(const FuseLogReader::ReadError& e) {
    PyErr_SetString(PyExc_OSError, e.what());
    return py::error_already_set();
  }
  static std::unique_ptr<FuseLogReader> open(const std::string& path) {
    try {
      return std::make_unique<FuseLogReader>(path, kDefaultMaxRecordBytes);
    } catch (const FuseLogReader::ReadError& e) {
      throw os_error(e);
    }
  }
  std::unique_ptr<FuseLogReader> reader_;
  FuseRecord record_;
};

/// `contactfuse run` (or `generate`) on a sensor log, in process: the robot folder and an optional run
/// config in, the output lines and the messages back. The lines are what the CLI writes, byte for byte.
py::object run_log(const std::string& log, const std::string& robot, const std::optional<std::string>& config_path,
                   bool events, const std::optional<int>& threads, bool generate) {
  RunConfig config = config_path ? load_run_config(*config_path) : RunConfig{};
  if (threads) config.generators.threads = config.integrator.threads = *threads;
  config.integrator.tracking.enabled = config.integrator.tracking.enabled || events;
  config.validate();
  const RobotDescription model = load_robot_description(robot);
  GeneratorSet generators(model.robot, model.sensors, config.generators);
  std::ifstream in(log, std::ios::binary);
  if (!in) {
    PyErr_SetString(PyExc_OSError, (log + ": cannot open for reading").c_str());
    throw py::error_already_set();
  }
  GenerateStreamOptions options;
  options.base_dir = std::filesystem::path(log).parent_path().string();
  options.detach_after_s = config.integrator.timeout_s;  // as the CLI: a quiet source is detached once its entries expired
  std::optional<Integrator> integrator;
  if (!generate) integrator.emplace(config.integrator);
  std::ostringstream out, err;
  GenerateStats stats;
  {
    py::gil_scoped_release release;
    stats = generate_stream(in, log, out, err, model.sensors, generators, integrator ? &*integrator : nullptr, options);
  }
  const std::string text = out.str();
  py::list lines;
  for (std::size_t begin = 0; begin < text.size();) {
    const std::size_t end = text.find('\n', begin);
    lines.append(py::str(text.substr(begin, end - begin + 1)));
    begin = end == std::string::npos ? text.size() : end + 1;
  }
  py::dict d;
  d["lines"] = lines, d["text"] = text, d["messages"] = err.str();
  d["records"] = stats.records, d["rejected"] = stats.rejected, d["sensor_frames"] = stats.sensor_frames;
  d["clouds"] = stats.clouds, d["failures"] = stats.failures, d["frames"] = stats.frames;
  return py::module_::import("types").attr("SimpleNamespace")(**d);
}

}  // namespace

PYBIND11_MODULE(contactfuse, m) {
  m.doc() = "contactfuse: where a robot is being touched, from every cue it has (fusion and condensation of contact hypotheses)";
  m.attr("__version__") = CONTACTFUSE_VERSION;
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<FrameError> frame_error(m, "FrameError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      input_error(e.what());
    } catch (const FrameError& e) {
      frame_error(e.what());
    } catch (const Error& e) {
      error(e.what());
    }
  });

  py::class_<PyIntegrator>(m, "Integrator", "Clouds in, frames of contacts out (the `fuse` job). One thread at a time.")
      .def(py::init<double, double, const std::string&, std::optional<double>, bool, int>(), py::arg("voxel") = kDefaultVoxelSizeM,
           py::arg("timeout") = 1.0, py::arg("method") = "cluster", py::arg("threshold") = py::none(),
           py::arg("events") = false, py::arg("threads") = 0,
           "voxel edge [m]; timeout [s]; method cluster, centroid or threshold; threshold None = the method's "
           "default; events: track contacts and report events; threads 0 = all cores")
      .def("declare_sources", &PyIntegrator::declare_sources, py::arg("sources"))
      .def("add_cloud", &PyIntegrator::add_cloud, py::arg("source"), py::arg("t"), py::arg("points"), py::arg("likelihood"),
           py::arg("type") = "regular", py::arg("force") = py::none(), py::arg("replace") = false,
           "Fuses one cloud; returns the frame it completed, or None. Raises InputError (nothing changed).")
      .def("detach", &PyIntegrator::detach, py::arg("source"), py::arg("t"))
      .def("take_frame", &PyIntegrator::take_frame, "Condenses now, whether or not the frame rule is met.")
      .def_property_readonly("now", &PyIntegrator::now)
      .def_property_readonly("voxel_count", &PyIntegrator::voxel_count);

  py::class_<LogReader>(m, "LogReader", "A `fuse` log (JSON Lines), record by record.")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def("__iter__", [](LogReader& r) -> LogReader& { return r; })
      .def("__next__", &LogReader::next);
  m.def("run", &run_log, py::arg("log"), py::arg("robot"), py::arg("config") = py::none(), py::arg("events") = false,
        py::arg("threads") = py::none(), py::arg("generate") = false,
        "`contactfuse run LOG --robot DIR` in process (generate=True: `contactfuse generate`): returns .lines "
        "(the CLI's output lines), .text, .messages (one per bad record) and the counts. Raises InputError, "
        "Error (robot or config files) or OSError.");
  m.def("read_log", [](const std::string& path) { return std::make_unique<LogReader>(path); }, py::arg("path"),
        "Iterates over a `fuse` log's records (kind header, cloud or detach).");
}
