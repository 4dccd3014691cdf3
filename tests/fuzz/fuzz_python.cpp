// The Python module's Integrator.add_cloud, called from an embedded interpreter with arguments made of
// the input's bytes: numpy arrays of any dtype (float64, float32, integers, bool, complex, objects,
// strings), shape (N×3, N, N×2, 3×N transposed, N×3×1, 0-d), memory order and stride; values from
// raw doubles (NaN, ±inf, denormals, 1e308) or small ones; likelihoods as a number, an array of the
// right or wrong length, or a string; forces or None; any type name, time and replace flag; with
// detaches and frames taken between the calls.
//
// What must hold: add_cloud returns a frame or None, or raises InputError or TypeError (pybind11's
// "incompatible arguments"); any other exception, a crash or a sanitizer report is a finding. A call
// that raises changes nothing as far as the voxel count shows: it is the same after it. The limits are
// small (64 points, 256 voxels) so that inputs reach them.
//
// The module is the one built in this (sanitized) build folder: CONTACTFUSE_PY_MODULE_DIR.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>
#include <pybind11/embed.h>
#include <pybind11/numpy.h>

namespace py = pybind11;

namespace {

struct Python {
  Python() {
    py::module_::import("sys").attr("path").attr("insert")(0, CONTACTFUSE_PY_MODULE_DIR);
    np = py::module_::import("numpy");
    cf = py::module_::import("contactfuse");
    input_error = cf.attr("InputError");
  }
  py::scoped_interpreter interpreter;
  py::object np, cf, input_error;
};

// Never destroyed: finalizing the interpreter at exit is not what is being tested.
Python& python() {
  static Python* p = [] {
    setenv("PYTHONMALLOC", "malloc", 1);  // every object on malloc, so that ASan sees an overrun of one
    return new Python();
  }();
  return *p;
}

const char* const kDtypes[] = {"float64", "float32", "int64", "int8", "uint16", "bool", "complex128", "object", "U4"};
const char* const kTypes[] = {"regular", "support", "null", "", "Regular", "nul\xc3\xa9"};
const char* const kSources[] = {"a", "b", "", "tactile"};

// n values: raw doubles from the input (any bit pattern), or small coordinates within a metre.
py::object values(FuzzedDataProvider& in, std::size_t n, bool raw) {
  std::vector<double> v(n);
  for (double& d : v) d = raw ? in.ConsumeFloatingPoint<double>() : in.ConsumeIntegralInRange<int>(-200, 200) * 0.005;
  return py::array_t<double>(static_cast<py::ssize_t>(n), v.data());
}

// An array of n "vectors of 3" in one of the shapes, dtypes and layouts a caller might pass.
py::object array_of(Python& p, FuzzedDataProvider& in, std::size_t n) {
  const bool raw = in.ConsumeBool();
  py::object a = values(in, 3 * n, raw);
  const int shape = in.ConsumeIntegralInRange(0, 6);
  if (shape == 0) a = a.attr("reshape")(n, 3);
  if (shape == 1) a = a.attr("reshape")(3, n).attr("T");  // Fortran order: the module's no-copy path
  if (shape == 2) a = a.attr("reshape")(n, 3, 1);
  if (shape == 3) a = a.attr("reshape")(n * 3);
  if (shape == 4) a = p.np.attr("concatenate")(py::make_tuple(a, a)).attr("reshape")(2 * n, 3)[py::slice(0, 2 * n, 2)];
  if (shape == 5)
    a = a.attr("reshape")(n, 3)[py::make_tuple(py::slice(py::none(), py::none(), py::none()), py::slice(0, 2, 1))];
  if (shape == 6) a = in.ConsumeBool() ? p.np.attr("float64")(1.0) : py::object(py::list());
  if (in.ConsumeBool())
    a = a.attr("astype")(kDtypes[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kDtypes) - 1)]);
  if (in.ConsumeBool()) a = p.np.attr("ascontiguousarray")(a);
  return a;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Python& p = python();
  FuzzedDataProvider in(data, size);
  py::gil_scoped_acquire gil;
  py::object fuser = p.cf.attr("Integrator")(py::arg("threads") = 1, py::arg("events") = in.ConsumeBool(),
                                             py::arg("max_cloud_points") = 64, py::arg("max_voxels") = 256);
  for (int step = 0; step < 8 && in.remaining_bytes() > 0; ++step) {
    const int op = in.ConsumeIntegralInRange(0, 9);
    const double t = in.ConsumeBool() ? in.ConsumeFloatingPoint<double>() : step * 0.01;
    const char* source = kSources[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kSources) - 1)];
    py::object points, likelihood, force = py::none();
    try {  // building the arguments may fail in numpy (a string that is no number): not a finding
      const std::size_t n = in.ConsumeIntegralInRange<std::size_t>(0, 80);
      points = array_of(p, in, n);
      const int l = in.ConsumeIntegralInRange(0, 4);
      likelihood =
          l == 0   ? py::object(py::float_(in.ConsumeFloatingPoint<double>()))
          : l == 1 ? py::object(py::int_(in.ConsumeIntegral<int>()))
          : l == 2 ? values(in, n + (in.ConsumeBool() ? 0 : 1), in.ConsumeBool()).attr("__abs__")()
          : l == 3 ? py::object(py::str("half"))
                   : values(in, n, false)
                         .attr("astype")(kDtypes[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kDtypes) - 1)]);
      if (in.ConsumeBool()) force = array_of(p, in, in.ConsumeBool() ? n : n + 1);
    } catch (const py::error_already_set&) {
      continue;
    }
    const auto voxels = fuser.attr("voxel_count").cast<std::size_t>();
    try {
      if (op == 8) {
        fuser.attr("detach")(source, t);
      } else if (op == 9) {
        (void)fuser.attr("take_frame")();
      } else {
        const char* type = kTypes[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kTypes) - 1)];
        (void)fuser.attr("add_cloud")(source, t, points, likelihood, py::arg("type") = type, py::arg("force") = force,
                                      py::arg("replace") = in.ConsumeBool());
      }
    } catch (py::error_already_set& e) {
      if (!e.matches(p.input_error) && !e.matches(PyExc_TypeError)) {
        std::fprintf(stderr, "add_cloud raised something other than InputError or TypeError: %s\n", e.what());
        std::abort();
      }
      if (op < 8 && fuser.attr("voxel_count").cast<std::size_t>() != voxels) {
        std::fprintf(stderr, "add_cloud raised (%s) but changed the space: %zu voxels before, %zu after\n", e.what(),
                     voxels, fuser.attr("voxel_count").cast<std::size_t>());
        std::abort();
      }
    }
  }
  return 0;
}
