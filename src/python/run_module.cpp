// contactfuse._run, the sensor side of the `contactfuse` Python package (pybind11): `contactfuse run`
// and `generate` in process. It links the whole library (generators: PCL; models: Embree, Assimp), so
// the package loads it on the first call of contactfuse.run (src/python/contactfuse/__init__.py). Its
// errors are the exception types of contactfuse._fusion.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <optional>
#include <sstream>
#include <string>

#include "contactfuse/core/errors.hpp"
#include "contactfuse/core/integrator.hpp"
#include "contactfuse/io/run_config.hpp"
#include "contactfuse/model/sensor_model.hpp"
#include "contactfuse/streams/generate_stream.hpp"

namespace py = pybind11;
using namespace contactfuse;

namespace {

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
  std::optional<LogInput> in;  // JSON Lines or .cfl
  try {
    in.emplace(LogInput::open(log));
  } catch (const InputError& e) {
    PyErr_SetString(PyExc_OSError, e.what());
    throw py::error_already_set();
  }
  GenerateStreamOptions options;
  options.base_dir = std::filesystem::path(log).parent_path().string();
  options.detach_after_s = config.integrator.timeout_s;  // as the CLI: a quiet source is detached once its entries expired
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
        py::arg("threads") = py::none(), py::arg("generate") = false);
}
