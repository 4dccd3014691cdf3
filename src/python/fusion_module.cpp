// contactfuse._fusion, the fusion part of the `contactfuse` Python package (pybind11): the integrator,
// frames as plain Python objects, and a reader for `fuse` logs. It links the core and the log formats
// only: `import contactfuse` loads no PCL, VTK, Embree or ROS (src/python/contactfuse/__init__.py;
// `run` is in _run, loaded on first use). Errors are Python exceptions carrying the message the CLI
// prints.
//
//   import contactfuse as cf
//   fuser = cf.Integrator(voxel=0.005, timeout=1.0, method="cluster", events=False, threads=0)
//   frame = fuser.add_cloud("tactile", 0.25, points, likelihood)   # points (N, 3), likelihood (N,) or a float
//   if frame: [(c.position, c.mass) for c in frame.contacts]
//   for record in cf.read_log("clouds.jsonl"): ...         or "clouds.cfl"
//
// The heavy calls (add_cloud, detach, take_frame, a log's next record) run with the GIL released, so
// other Python threads go on meanwhile; one Integrator must still be used by one thread at a time.
// A cloud's arrays are used in place when they are float64 with contiguous columns (points and force
// as (N, 3) in Fortran order, likelihood 1-D); other layouts are copied once into columns.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/core/integrator.hpp"
#include "contactfuse/streams/fuse_stream.hpp"
#include "io/frame_writer.hpp"
#include "io/fuse_log_reader.hpp"
#include "python/frame_objects.hpp"

namespace py = pybind11;
using namespace contactfuse;
using contactfuse::python::to_python;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// The cloud from numpy: points (N, 3); likelihood (N,) or one value for all; force (N, 3) or None.
/// A cloud handed to the integrator: a view of the caller's arrays where their layout is the
/// integrator's (float64, each column contiguous), else of copies held here. `keep` holds the
/// converted arrays alive as long as the view.
struct PyCloud {
  HypothesisCloudView view;
  std::vector<double> owned[7];  // x, y, z, likelihood, fx, fy, fz: filled only when copied
  std::vector<py::object> keep;
};

/// Columns of an (N, 3) array: without a copy when it is float64 in Fortran order (columns
/// contiguous, e.g. np.asfortranarray(p) or a (3, N) array's .T), else copied into `x`, `y`, `z`.
void columns(const py::object& value, const char* what, std::size_t expect_n, bool check_n, PyCloud& c,
             std::span<const double>& x, std::span<const double>& y, std::span<const double>& z, int first_owned,
             const HypothesisSpaceLimits& limits) {
  using F = py::array_t<double, py::array::f_style>;
  py::array a = py::array::ensure(value);
  if (!a) throw InputError(std::string(what) + " must be an array of shape (N, 3)");
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(std::string(what) + " must be an array of shape (N, 3), got " + std::to_string(a.ndim()) +
                     " dimensions");
  const auto n = static_cast<std::size_t>(a.shape(0));
  if (check_n && n != expect_n)
    throw InputError(std::string(what) + " must be an array of shape (" + std::to_string(expect_n) +
                     ", 3), one vector a point");
  limits.check_cloud_points(n);  // before the copy below
  if (n == 0) return;
  if (F::check_(a) && (a.flags() & py::array::f_style) && a.strides(0) == static_cast<py::ssize_t>(sizeof(double))) {
    const auto* base = static_cast<const double*>(a.data());
    const auto column = static_cast<std::size_t>(a.strides(1)) / sizeof(double);
    x = {base, n}, y = {base + column, n}, z = {base + 2 * column, n};
    c.keep.push_back(a);
    return;
  }
  const Array p = Array::ensure(a);
  if (!p) throw InputError(std::string(what) + " must be an array of numbers");
  auto v = p.unchecked<2>();
  std::vector<double>* out = &c.owned[first_owned];
  for (int k = 0; k < 3; ++k) out[k].resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<py::ssize_t>(i);
    out[0][i] = v(r, 0), out[1][i] = v(r, 1), out[2][i] = v(r, 2);
  }
  x = out[0], y = out[1], z = out[2];
}

void make_cloud(const std::string& source, double t_s, const py::object& points, const py::object& likelihood,
                const std::string& type, const py::object& force, bool replace, const HypothesisSpaceLimits& limits,
                PyCloud& c) {
  HypothesisCloudView& v = c.view;
  v.source = source;
  v.t_s = t_s;
  v.replace = replace;
  if (!parse_hypothesis_type(type, v.type)) throw InputError("type \"" + type + "\" is not regular, support or null");
  columns(points, "points", 0, false, c, v.x_m, v.y_m, v.z_m, 0, limits);
  const std::size_t n = v.x_m.size();
  if (py::isinstance<py::float_>(likelihood) || py::isinstance<py::int_>(likelihood)) {
    c.owned[3].assign(n, likelihood.cast<double>());
    v.likelihood = c.owned[3];
  } else {
    const Array l = Array::ensure(likelihood);  // a float64 contiguous array is taken as it is
    if (!l) throw InputError("likelihood must be a number or an array of numbers");
    if (l.ndim() != 1 || static_cast<std::size_t>(l.shape(0)) != n)
      throw InputError("likelihood has " + std::to_string(l.ndim() == 1 ? l.shape(0) : -1) + " values for " +
                       std::to_string(n) + " points");
    if (n > 0) v.likelihood = {l.data(), n};
    c.keep.push_back(l);
  }
  if (!force.is_none()) columns(force, "force", n, true, c, v.fx_n, v.fy_n, v.fz_n, 4, limits);
}

py::array_t<double> points_of(const HypothesisCloudView& c) {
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
               int threads, std::size_t max_cloud_points, std::size_t max_voxels, double merge_radius,
               std::size_t max_contacts)
      : integrator_(config(voxel, timeout, method, threshold, events, threads, {max_cloud_points, max_voxels},
                           merge_radius, max_contacts)) {}

  void declare_sources(const std::vector<std::string>& sources) { integrator_.declare_sources(sources); }

  py::object add_cloud(const std::string& source, double t, const py::object& points, const py::object& likelihood,
                       const std::string& type, const py::object& force, bool replace) {
    PyCloud cloud;
    make_cloud(source, t, points, likelihood, type, force, replace, integrator_.config().limits, cloud);
    std::optional<Frame> frame;
    {
      py::gil_scoped_release release;  // the arrays stay alive: `cloud.keep` and the arguments hold them
      frame = integrator_.add_cloud(cloud.view);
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
  static IntegratorConfig config(double voxel, double timeout, const std::string& method,
                                 std::optional<double> threshold, bool events, int threads,
                                 const HypothesisSpace::Limits& limits, double merge_radius, std::size_t max_contacts) {
    IntegratorConfig c;
    c.condensation.merge_radius_m = merge_radius;  // validated by the Integrator
    c.condensation.max_contacts = max_contacts;
    c.limits = limits;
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
    FuseRecordView& r = record_;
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
      case FuseRecord::Kind::kHeader: d["kind"] = "header", d["sources"] = r.sources; break;
      case FuseRecord::Kind::kDetach:
        d["kind"] = "detach", d["source"] = std::string(r.cloud.source), d["t"] = r.cloud.t_s;
        break;
      case FuseRecord::Kind::kCloud: {
        d["kind"] = "cloud", d["source"] = std::string(r.cloud.source), d["t"] = r.cloud.t_s;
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
  FuseRecordView record_;
};

}  // namespace

PYBIND11_MODULE(_fusion, m) {
  m.doc() =
      "contactfuse: where a robot is being touched, from every cue it has (fusion and condensation of contact "
      "hypotheses)";
  m.attr("__version__") = CONTACTFUSE_VERSION;
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<FrameError> frame_error(m, "FrameError", error.ptr());
  // NOLINTNEXTLINE(performance-unnecessary-value-param): pybind11 takes a void(*)(std::exception_ptr)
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
      .def(py::init<double, double, const std::string&, std::optional<double>, bool, int, std::size_t, std::size_t,
                    double, std::size_t>(),
           py::arg("voxel") = kDefaultVoxelSizeM, py::arg("timeout") = 1.0, py::arg("method") = "cluster",
           py::arg("threshold") = py::none(), py::arg("events") = false, py::arg("threads") = 0,
           py::arg("max_cloud_points") = HypothesisSpace::Limits{}.max_cloud_points,
           py::arg("max_voxels") = HypothesisSpace::Limits{}.max_voxels, py::arg("merge_radius") = 0.0,
           py::arg("max_contacts") = CondensationConfig::kDefaultMaxContacts,
           "voxel edge [m]; timeout [s]; method cluster, centroid or threshold; threshold None = the method's "
           "default; events: track contacts and report events; threads 0 = all cores; a cloud of more than "
           "max_cloud_points points, or one that would make the space hold more than max_voxels voxels, "
           "raises InputError (nothing changed); merge_radius [m]: contacts closer than this are merged, "
           "0 = none (fuse --merge-radius; run's config uses 0.03); max_contacts: contacts a frame reports, "
           "the most massive (frame.contacts_dropped counts the rest)")
      .def("declare_sources", &PyIntegrator::declare_sources, py::arg("sources"))
      .def("add_cloud", &PyIntegrator::add_cloud, py::arg("source"), py::arg("t"), py::arg("points"),
           py::arg("likelihood"), py::arg("type") = "regular", py::arg("force") = py::none(),
           py::arg("replace") = false,
           "Fuses one cloud; returns the frame it completed, or None. Raises InputError (nothing changed).")
      .def("detach", &PyIntegrator::detach, py::arg("source"), py::arg("t"))
      .def("take_frame", &PyIntegrator::take_frame, "Condenses now, whether or not the frame rule is met.")
      .def_property_readonly("now", &PyIntegrator::now)
      .def_property_readonly("voxel_count", &PyIntegrator::voxel_count);

  py::class_<LogReader>(m, "LogReader", "A `fuse` log (JSON Lines or .cfl), record by record.")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def("__iter__", [](LogReader& r) -> LogReader& { return r; })
      .def("__next__", &LogReader::next);
  m.def(
      "read_log", [](const std::string& path) { return std::make_unique<LogReader>(path); }, py::arg("path"),
      "Iterates over a `fuse` log's records (kind header, cloud or detach), JSON Lines or .cfl (told by its "
      "first bytes). .line is the record's line, or its chunk in a .cfl log. A bad record raises InputError "
      "and the iteration can go on; damage in a .cfl log raises InputError once, then the log ends.");
}
