// contactfuse._run, the sensor side of the `contactfuse` Python package (pybind11): `contactfuse run`
// and `generate` in process. It links the whole library (generators: PCL; models: Embree, Assimp), so
// the package loads it on the first call of contactfuse.run (src/python/contactfuse/__init__.py). Its
// errors are the exception types of contactfuse._fusion.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/core/integrator.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/streams/generate_stream.hpp"
#include "contactfuse/generators/generator.hpp"
#include "contactfuse/streams/pipeline.hpp"
#include "python/frame_objects.hpp"

namespace py = pybind11;
using namespace contactfuse;

namespace {

/// `contactfuse run` (or `generate`) on a sensor log, in process: the robot folder and an optional run
/// config in, the output lines and the messages back. The lines are what the CLI writes, byte for byte.
/// generators={name: fn or (fn, [inputs])} as generators (PyGenerator), in the dict's order.
std::vector<std::pair<std::string, std::unique_ptr<Generator>>> python_generators(const std::optional<py::dict>& dict);

py::object run_log(const std::string& log, const std::string& robot, const std::optional<std::string>& config_path,
                   bool events, const std::optional<int>& threads, bool generate,
                   const std::optional<py::dict>& python) {
  RunConfig config = config_path ? load_run_config(*config_path) : RunConfig{};
  if (threads) config.generators.threads = config.integrator.threads = *threads;
  config.integrator.tracking.enabled = config.integrator.tracking.enabled || events;
  config.validate();
  const RobotDescription model = load_robot_description(robot);
  GeneratorSet generators(model.robot, model.sensors, config.generators);
  for (auto& [name, generator] : python_generators(python)) generators.add_generator(name, std::move(generator));
  std::optional<LogInput> in;  // JSON Lines or .cfl
  try {
    in.emplace(LogInput::open(log));
  } catch (const InputError& e) {
    PyErr_SetString(PyExc_OSError, e.what());
    throw py::error_already_set();
  }
  GenerateStreamOptions options;
  options.base_dir = std::filesystem::path(log).parent_path().string();
  options.detach_after_s =
      config.integrator.timeout_s;  // as the CLI: a quiet source is detached once its entries expired
  std::optional<Integrator> integrator;
  if (!generate) integrator.emplace(config.integrator);
  std::ostringstream out, err;
  for (const std::string& w : model.spheres.warnings) err << "warning: " << w << '\n';
  GenerateStats stats;
  {
    py::gil_scoped_release release;
    stats = generate_log(*in, out, err, model.sensors, generators, integrator ? &*integrator : nullptr, options);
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

/// A Python callable as a generator (generators/generator.hpp): called with the frame as a namespace
/// (.t, .joints, .joints_updated, .hand_commanded, .hand_actuated, .wrench, .tactile, .points,
/// .points_frame, .object), it returns (points (N, 3), likelihood (N,) or one number) or None (no
/// hypotheses: an empty cloud). Runs with the GIL held, on a worker thread of the set.
class PyGenerator final : public Generator {
 public:
  PyGenerator(py::function fn, unsigned inputs) : fn_(std::move(fn)), inputs_(inputs) {}
  ~PyGenerator() override {
    py::gil_scoped_acquire gil;
    fn_ = py::function();
  }
  [[nodiscard]] unsigned inputs() const override { return inputs_; }

  HypothesisCloud generate(const SensorFrame& frame, const GeneratorContext&) override {
    py::gil_scoped_acquire gil;
    try {
      const py::object result = fn_(namespace_of(frame));
      HypothesisCloud cloud;
      if (result.is_none()) return cloud;
      const auto pair = result.cast<py::tuple>();
      if (pair.size() != 2) throw InputError("a Python generator returns (points, likelihood) or None");
      const auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(pair[0]);
      if (!p || p.ndim() != 2 || p.shape(1) != 3) throw InputError("a Python generator's points must be (N, 3)");
      const auto n = static_cast<std::size_t>(p.shape(0));
      const auto l = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(pair[1]);
      if (!l || !(l.ndim() == 0 || (l.ndim() == 1 && static_cast<std::size_t>(l.shape(0)) == n)))
        throw InputError("a Python generator's likelihood must be one number or one a point");
      const auto pts = p.unchecked<2>();
      cloud.reserve(n);
      for (std::size_t i = 0; i < n; ++i) {
        const auto k = static_cast<py::ssize_t>(i);
        cloud.push_back(pts(k, 0), pts(k, 1), pts(k, 2), l.ndim() == 0 ? *l.data() : l.data()[i]);
      }
      return cloud;  // the integrator checks the values (finite, likelihood in [0, 1])
    } catch (py::error_already_set& e) {  // the message now, with the GIL: the set catches std::exception
      throw std::runtime_error(std::string("Python: ") + e.what());
    } catch (const py::cast_error& e) {
      throw InputError(std::string("a Python generator returns (points, likelihood) or None: ") + e.what());
    }
  }

 private:
  static py::object namespace_of(const SensorFrame& f) {
    py::dict d;
    d["t"] = f.t_s, d["joints"] = py::cast(f.joints), d["joints_updated"] = f.joints_updated;
    d["hand_commanded"] = f.hand_commanded, d["hand_actuated"] = f.hand_actuated;
    d["wrench"] =
        f.wrench ? py::object(py::make_tuple(f.wrench->force_n.x(), f.wrench->force_n.y(), f.wrench->force_n.z(),
                                             f.wrench->torque_nm.x(), f.wrench->torque_nm.y(), f.wrench->torque_nm.z()))
                 : py::object(py::none());
    py::dict tactile;
    for (const TactileReading& t : f.tactile)
      tactile[py::str(t.pad)] = py::array_t<double>(t.values.size(), t.values.data());
    d["tactile"] = tactile;
    if (f.points) {
      py::array_t<double> xyz({static_cast<py::ssize_t>(f.points->size()), py::ssize_t{3}});
      auto m = xyz.mutable_unchecked<2>();
      for (std::size_t i = 0; i < f.points->size(); ++i) {
        const auto k = static_cast<py::ssize_t>(i);
        m(k, 0) = f.points->x[i], m(k, 1) = f.points->y[i], m(k, 2) = f.points->z[i];
      }
      d["points"] = xyz;
    } else {
      d["points"] = py::none();
    }
    d["points_frame"] = f.points_in_camera_frame ? "camera" : "root";
    if (f.object) {
      py::dict o;
      o["mesh"] = f.object->mesh_path;
      o["position"] = contactfuse::python::vector3(f.object->pose.translation());
      const Eigen::Quaterniond q(f.object->pose.linear());
      o["orientation"] = py::make_tuple(q.x(), q.y(), q.z(), q.w());
      d["object"] = o;
    } else {
      d["object"] = py::none();
    }
    return py::module_::import("types").attr("SimpleNamespace")(**d);
  }

  py::function fn_;
  unsigned inputs_;
};

/// "joints", "wrench", "tactile", "points", "object", "every_frame" → GeneratorInput flags.
unsigned generator_inputs(const std::vector<std::string>& names) {
  static const std::map<std::string, unsigned> flags = {{"joints", kJointsInput},   {"wrench", kWrenchInput},
                                                        {"tactile", kTactileInput}, {"points", kPointsInput},
                                                        {"object", kObjectInput},   {"every_frame", kEveryFrame}};
  unsigned out = 0;
  for (const std::string& n : names) {
    const auto it = flags.find(n);
    if (it == flags.end())
      throw InputError("generator input '" + n +
                       "' is not one of joints, wrench, tactile, points, object, every_frame");
    out |= it->second;
  }
  return out;
}

std::vector<std::pair<std::string, std::unique_ptr<Generator>>> python_generators(const std::optional<py::dict>& dict) {
  std::vector<std::pair<std::string, std::unique_ptr<Generator>>> out;
  if (!dict) return out;
  for (const auto& [key, value] : *dict) {
    const std::string name = py::str(key).cast<std::string>();
    unsigned inputs = kEveryFrame;
    py::object fn = py::reinterpret_borrow<py::object>(value);
    if (py::isinstance<py::tuple>(value)) {  // (callable, [inputs])
      const auto pair = value.cast<py::tuple>();
      if (pair.size() != 2) throw InputError("generator '" + name + "': give a callable or (callable, [inputs])");
      fn = pair[0];
      inputs = generator_inputs(pair[1].cast<std::vector<std::string>>());
    }
    if (!PyCallable_Check(fn.ptr())) throw InputError("generator '" + name + "' is not callable");
    out.emplace_back(name, std::make_unique<PyGenerator>(fn.cast<py::function>(), inputs));
  }
  return out;
}

/// contactfuse.Pipeline: streams/pipeline.hpp with numpy and dicts in, frame objects out.
class PyPipeline {
 public:
  PyPipeline(const std::string& robot, const std::optional<std::string>& config_path, const std::optional<int>& threads,
             bool events, const std::optional<py::dict>& generators) {
    RunConfig config = config_path ? load_run_config(*config_path) : RunConfig{};
    if (threads) config.generators.threads = config.integrator.threads = *threads;
    config.integrator.tracking.enabled = config.integrator.tracking.enabled || events;
    pipeline_.emplace(Pipeline::from_folder(robot, std::move(config)));
    for (auto& [name, generator] : python_generators(generators)) pipeline_->add_generator(name, std::move(generator));
  }

  py::object step(double t, const std::optional<std::map<std::string, double>>& joints,
                  std::optional<bool> hand_commanded, std::optional<bool> hand_actuated, const py::object& wrench,
                  const py::object& tactile, const py::object& points, const std::string& points_frame,
                  const py::object& object) {
    SensorReadings r;
    r.t_s = t;
    if (joints) r.joints = JointValues(joints->begin(), joints->end());
    r.hand_commanded = hand_commanded, r.hand_actuated = hand_actuated;
    if (!wrench.is_none()) {
      const auto w = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(wrench);
      if (!w || w.ndim() != 1 || w.shape(0) != 6) throw InputError("wrench must be [fx, fy, fz, tx, ty, tz]");
      r.wrench = Wrench{Eigen::Vector3d(w.at(0), w.at(1), w.at(2)), Eigen::Vector3d(w.at(3), w.at(4), w.at(5))};
    }
    if (!tactile.is_none()) {
      if (!py::isinstance<py::dict>(tactile))
        throw InputError("tactile must be a dict of pad id: values (rows x cols, row-major)");
      for (const auto& [pad, values] : tactile.cast<py::dict>()) {
        const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values);
        if (!v) throw InputError("tactile pad " + py::str(pad).cast<std::string>() + ": values must be numbers");
        TactileReading reading;
        reading.pad = py::str(pad).cast<std::string>();
        reading.values.assign(v.data(), v.data() + v.size());  // (rows, cols) or flat, row-major
        r.tactile.push_back(std::move(reading));
      }
    }
    if (!points.is_none()) {
      const auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
      if (!p || p.ndim() != 2 || p.shape(1) != 3) throw InputError("points must be an array of shape (N, 3)");
      PointCloudSoA cloud;
      const auto n = static_cast<std::size_t>(p.shape(0));
      cloud.x.resize(n), cloud.y.resize(n), cloud.z.resize(n);
      const auto a = p.unchecked<2>();
      for (std::size_t i = 0; i < n; ++i) {
        const auto k = static_cast<py::ssize_t>(i);
        cloud.x[i] = a(k, 0), cloud.y[i] = a(k, 1), cloud.z[i] = a(k, 2);
      }
      r.points = std::move(cloud);
      if (points_frame != "camera" && points_frame != "root")
        throw InputError("points_frame must be \"camera\" or \"root\", got \"" + points_frame + '"');
      r.points_in_camera_frame = points_frame == "camera";
    }
    if (!object.is_none()) r.object = object_pose(object);
    PipelineStep out;
    {
      py::gil_scoped_release release;
      out = pipeline_->step(std::move(r));
    }
    const bool events = pipeline_->config().integrator.tracking.enabled;
    py::list frames, failures, fusion_failures;
    for (const Frame& f : out.frames) frames.append(contactfuse::python::to_python(f, events));
    for (const GeneratorFailure& f : out.failures) failures.append(py::make_tuple(f.generator, f.message));
    for (const FusionFailure& f : out.fusion_failures)
      fusion_failures.append(py::make_tuple(f.source, f.t_s, f.message));
    py::dict d;
    d["frames"] = frames, d["clouds"] = out.clouds, d["warnings"] = out.warnings, d["failures"] = failures;
    d["fusion_failures"] = fusion_failures;
    return py::module_::import("types").attr("SimpleNamespace")(**d);
  }

  /// A sensor log's scene record: what is given replaces the config's, before the first view.
  void set_scene(std::optional<bool> table, std::optional<double> table_height_m,
                 std::optional<double> table_half_size_m,
                 const std::optional<std::vector<std::vector<std::vector<double>>>>& boxes) {
    SceneUpdate update;
    update.table = table, update.table_height_m = table_height_m, update.table_half_size_m = table_half_size_m;
    if (boxes) {
      std::vector<NullBox> out;
      for (const auto& b : *boxes) {
        if (b.size() != 2 || b[0].size() != 3 || b[1].size() != 3)
          throw InputError("scene boxes must be [[min x, y, z], [max x, y, z]] each");
        out.push_back(NullBox{Eigen::Vector3d(b[0][0], b[0][1], b[0][2]), Eigen::Vector3d(b[1][0], b[1][1], b[1][2])});
      }
      update.boxes = std::move(out);
    }
    pipeline_->set_scene(update);
  }

 private:
  /// {"position": [x, y, z], "orientation": [qx, qy, qz, qw], "mesh": path}, as an object_pose record.
  static ObjectPose object_pose(const py::object& object) {
    if (!py::isinstance<py::dict>(object))
      throw InputError(
          "object must be a dict {\"position\": [x, y, z], \"orientation\": [qx, qy, qz, qw], \"mesh\": path}");
    const py::dict d = object.cast<py::dict>();
    for (const auto& [key, value] : d) {
      const std::string k = py::str(key).cast<std::string>();
      if (k != "position" && k != "orientation" && k != "mesh")
        throw InputError("object has an unknown field \"" + k + '"');
    }
    if (!d.contains("position") || !d.contains("orientation"))
      throw InputError("object needs \"position\" and \"orientation\"");
    const auto p = d["position"].cast<std::vector<double>>(), q = d["orientation"].cast<std::vector<double>>();
    if (p.size() != 3) throw InputError("object position must be [x, y, z]");
    if (q.size() != 4) throw InputError("object orientation must be a quaternion [qx, qy, qz, qw]");
    return contactfuse::object_pose(Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Vector4d(q[0], q[1], q[2], q[3]),
                                    d.contains("mesh") ? d["mesh"].cast<std::string>() : std::string());
  }

  std::optional<Pipeline> pipeline_;
};

}  // namespace

PYBIND11_MODULE(_run, m) {
  m.doc() = "contactfuse run and generate in process; use contactfuse.run";
  // The package's exception types, so that `except contactfuse.InputError` catches these too.
  const py::module_ fusion = py::module_::import("contactfuse._fusion");
  // References kept for the life of the process (a static py::object would be released after the
  // interpreter is gone).
  static PyObject* const error = py::object(fusion.attr("Error")).release().ptr();
  static PyObject* const input_error = py::object(fusion.attr("InputError")).release().ptr();
  static PyObject* const frame_error = py::object(fusion.attr("FrameError")).release().ptr();
  // NOLINTNEXTLINE(performance-unnecessary-value-param): pybind11 takes a void(*)(std::exception_ptr)
  py::register_local_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error, e.what());
    } catch (const FrameError& e) {
      PyErr_SetString(frame_error, e.what());
    } catch (const Error& e) {
      PyErr_SetString(error, e.what());
    }
  });
  m.def("run", &run_log, py::arg("log"), py::arg("robot"), py::arg("config") = py::none(), py::arg("events") = false,
        py::arg("threads") = py::none(), py::arg("generate") = false, py::arg("generators") = py::none());
  py::class_<PyPipeline>(
      m, "Pipeline",
      "The whole method online, one sensor frame a step (streams/pipeline.hpp): "
      "Pipeline(robot_folder, config=None, threads=None, events=False).step(t, joints={name: value}, "
      "hand_commanded=, hand_actuated=, wrench=[fx, fy, fz, tx, ty, tz], tactile={pad: values}, "
      "points=(N, 3), points_frame='camera' or 'root', object={'position', 'orientation' [qx, qy, qz, qw], "
      "'mesh'}) returns .frames (the frames the step completed, as Integrator.add_cloud's), .clouds, "
      ".warnings, .failures [(generator, message)] and .fusion_failures [(source, t, message)]. Joints and "
      "the hand flags hold until given again; the rest belongs to its step. Over a sensor log the frames "
      "are what `contactfuse run` writes. Bad readings raise InputError and change nothing; the GIL is "
      "released while a step runs. generators={name: fn or (fn, ['joints', 'wrench', 'tactile', 'points', 'object', "
      "'every_frame'])}: Python generators beside the built-ins; fn(frame) returns (points (N, 3), "
      "likelihood) or None, and its clouds' source is its name.")
      .def(py::init<const std::string&, const std::optional<std::string>&, const std::optional<int>&, bool,
                    const std::optional<py::dict>&>(),
           py::arg("robot"), py::arg("config") = py::none(), py::arg("threads") = py::none(), py::arg("events") = false,
           py::arg("generators") = py::none())
      .def("step", &PyPipeline::step, py::arg("t"), py::arg("joints") = py::none(),
           py::arg("hand_commanded") = py::none(), py::arg("hand_actuated") = py::none(),
           py::arg("wrench") = py::none(), py::arg("tactile") = py::none(), py::arg("points") = py::none(),
           py::arg("points_frame") = "camera", py::arg("object") = py::none())
      .def("set_scene", &PyPipeline::set_scene,
           "A sensor log's scene record, before the first step with points: table (bool), table_height_m, "
           "table_half_size_m, boxes [[min xyz], [max xyz]] (replacing the config's); what is not given stays. "
           "After the range generator's first view, or for a bad value, raises InputError and changes nothing.",
           py::arg("table") = py::none(), py::arg("table_height_m") = py::none(),
           py::arg("table_half_size_m") = py::none(), py::arg("boxes") = py::none());
}
