// The Python module `hjzones` (pybind11 + numpy): zones opened for queries (zone.hpp), their grids
// as numpy arrays without a copy, world poses to joint coordinates, the computation of a
// scenario's zone with a progress callback, and (scene_bindings.cpp) scenes and perception metrics.
// docs/queries.md shows it in use.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hjzones/compute_job.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/zone.hpp"
#include "hjzones/zone_file.hpp"
#include "hjzones/zones.hpp"
#include "python_job.hpp"
#include "scene_bindings.hpp"
#include "verification_bindings.hpp"

namespace py = pybind11;
using namespace pybind11::literals;
using namespace hjzones;

namespace {

using StateArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// (n, rank) or (rank,) states: the row count, or nullopt for one state.
std::optional<py::ssize_t> rows(const Zone& z, const StateArray& s) {
  const py::ssize_t d = z.rank();
  if (s.ndim() == 1 && s.shape(0) == d) return std::nullopt;
  if (s.ndim() == 2 && s.shape(1) == d) return s.shape(0);
  throw py::value_error("states must have shape (n, " + std::to_string(d) + ") or (" +
                        std::to_string(d) + ",) for this zone's axes");
}

py::object values(const Zone& z, const StateArray& s, const std::string& dataset, int threads) {
  const ZoneDataset d = parse_zone_dataset(dataset);
  const auto n = rows(z, s);
  if (!n) return py::float_(z.value(std::span<const double>(s.data(), std::size_t(z.rank())), d));
  py::array_t<double> out(*n);
  {
    py::gil_scoped_release release;
    z.value(std::span<const double>(s.data(), std::size_t(s.size())),
            std::span<double>(out.mutable_data(), std::size_t(*n)), d, threads);
  }
  return out;
}

py::object verdicts(const Zone& z, const StateArray& s, double margin, const std::string& dataset,
                    int threads) {
  const ZoneDataset d = parse_zone_dataset(dataset);
  const auto n = rows(z, s);
  if (!n)
    return py::cast(z.verdict(std::span<const double>(s.data(), std::size_t(z.rank())), margin, d));
  std::vector<ZoneVerdict> v(static_cast<std::size_t>(*n));
  {
    py::gil_scoped_release release;
    z.verdict(std::span<const double>(s.data(), std::size_t(s.size())), v, margin, d, threads);
  }
  py::array_t<std::uint8_t> out(*n);
  for (py::ssize_t i = 0; i < *n; ++i) out.mutable_at(i) = std::uint8_t(v[std::size_t(i)]);
  return out;
}

// The grid's values, shaped by the axes, read-only, sharing the zone's memory (kept alive by it).
py::array grid(py::object self, const std::string& dataset) {
  const Zone& z = self.cast<const Zone&>();
  const std::span<const float> v = z.values(parse_zone_dataset(dataset));
  std::vector<py::ssize_t> shape, strides(std::size_t(z.rank()));
  for (const Axis& a : z.axes()) shape.push_back(a.points);
  py::ssize_t stride = sizeof(float);
  for (int k = z.rank() - 1; k >= 0; --k)
    strides[std::size_t(k)] = stride, stride *= shape[std::size_t(k)];
  py::array a(py::dtype::of<float>(), shape, strides, v.data(), self);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// Computes the zone of `scenario` into `out`: the command line's `hjzones compute` (the same
// job, compute_job.hpp: its checks before the first step, checkpoints, resume, warnings), with
// progress(phase, time reached, horizon) after each step and log(line) for each line the command
// line prints. Ctrl-C stops it (KeyboardInterrupt, python_job.hpp) and leaves a checkpoint for
// resume=True; the job's warnings become RuntimeWarning once it ends.
Zone compute(const std::string& scenario, const std::string& out, bool baseline, int threads,
             const std::function<void(const std::string&, double, double)>& progress,
             const std::function<void(const std::string&)>& log, bool resume,
             double checkpoint_every, const std::string& accuracy, double memory_per_rank_mib) {
  ComputeJob job;
  job.scenario = scenario;
  job.out = out;
  job.baseline = baseline;
  if (threads) job.threads = threads;
  job.resume = resume;
  job.checkpoint_every = checkpoint_every;
  job.accuracy = accuracy;
  job.memory_per_rank_mib = memory_per_rank_mib;
  PythonJob py_job;
  ComputeJobEvents events;
  events.stop_requested = py_job.stop_flag();
  events.on_step = [&](const std::string& phase, const StepInfo& s) {
    if (progress) py_job.call([&] { progress(phase, s.time, s.horizon); });
  };
  events.message = [&](const std::string& line) {
    if (log) py_job.call([&] { log(line); });
  };
  events.warning = [&](const std::string& line) { py_job.warning(line); };
  const ComputeJobSummary summary =
      py_job.run("hjzones.compute", [&] { return run_compute_job(job, events); });
  if (!summary.written)
    throw std::runtime_error("compute: stopped early (" +
                             std::string(to_string(summary.zone.reason)) + "); " + out +
                             " not written");
  return Zone(out);
}

// pybind11 reads numpy's array and dtype structs by its own copies of their layout, which numpy 2
// changed and pybind11 follows from 2.12 on: a module built with an older pybind11 (Debian 12 has
// 2.10) returns wrong values under numpy 2 (a grid view's values, a state's coordinates). Refused
// at import, naming both versions, rather than answered wrongly.
void require_a_numpy_this_build_reads() {
#if PYBIND11_VERSION_HEX < 0x020C0000
  const std::string numpy = py::module_::import("numpy").attr("__version__").cast<std::string>();
  if (std::atoi(numpy.c_str()) < 2) return;
  const std::string pybind11 =
      std::to_string(PYBIND11_VERSION_MAJOR) + "." + std::to_string(PYBIND11_VERSION_MINOR);
  throw py::import_error("hjzones: this module was built with pybind11 " + pybind11 +
                         ", which cannot read numpy " + numpy +
                         "'s arrays (numpy 2 needs pybind11 2.12 or later): install hjzones with "
                         "`python -m pip install .` (pyproject.toml asks for a newer pybind11), "
                         "or use numpy < 2 here");
#endif
}

}  // namespace

PYBIND11_MODULE(hjzones, m) {
  require_a_numpy_this_build_reads();
  m.doc() = "hjzones: Hamilton-Jacobi perception safety zones (docs/queries.md)";
  py::enum_<ZoneVerdict>(m, "Verdict", "a query's answer; verdict arrays hold these as uint8")
      .value("INSIDE", ZoneVerdict::Inside)
      .value("OUTSIDE", ZoneVerdict::Outside)
      .value("OFF_GRID", ZoneVerdict::OffGrid);
  py::class_<Pose>(m, "Pose", "a vehicle in the world: x, y (m), heading (rad), speed (m/s)")
      .def(py::init<double, double, double, double>(), "x"_a, "y"_a, "heading"_a, "speed"_a)
      .def_readwrite("x", &Pose::x)
      .def_readwrite("y", &Pose::y)
      .def_readwrite("heading", &Pose::heading)
      .def_readwrite("speed", &Pose::speed);
  py::class_<Frame>(m, "Frame", "a maneuver's reference: origin x, y (m), x-axis heading (rad)")
      .def(py::init<double, double, double>(), "x"_a, "y"_a, "heading"_a)
      .def_readwrite("x", &Frame::x)
      .def_readwrite("y", &Frame::y)
      .def_readwrite("heading", &Frame::heading);
  py::class_<Zone>(m, "Zone", "a zone file opened for queries")
      .def(py::init<const std::string&>(), "path"_a)
      .def_property_readonly("rank", &Zone::rank)
      .def_property_readonly("has_baseline", &Zone::has_baseline)
      .def_property_readonly("value_margin", [](const Zone& z) { return z.value_margin().uniform; })
      .def_property_readonly("value_margin_per_clearance",
                             [](const Zone& z) { return z.value_margin().per_clearance; })
      .def_property_readonly("baseline_value_margin",
                             [](const Zone& z) { return z.baseline_value_margin().uniform; })
      .def_property_readonly("baseline_value_margin_per_clearance",
                             [](const Zone& z) { return z.baseline_value_margin().per_clearance; })
      .def_property_readonly(
          "maneuver",
          [](const Zone& z) { return std::string(maneuver_name(z.scenario().maneuver)); })
      .def_property_readonly("axis_names", &Zone::axis_names)
      .def(
          "coordinates",
          [](const Zone& z, int k) {
            if (k < 0 || k >= z.rank()) throw py::index_error("no axis " + std::to_string(k));
            const Axis& a = z.axes()[std::size_t(k)];
            py::array_t<double> c(a.points);
            for (int i = 0; i < a.points; ++i) c.mutable_at(i) = a.coordinate(i);
            return c;
          },
          "axis"_a, "the node coordinates of axis k")
      .def("grid", &grid, "dataset"_a = "zone",
           "the values on the grid, shaped by the axes; read-only, no copy")
      .def("value", &values, "states"_a, "dataset"_a = "zone", "threads"_a = 0,
           "V at (n, rank) states (NaN off the grid), or at one (rank,) state")
      .def("verdict", &verdicts, "states"_a, "margin"_a = 0.0, "dataset"_a = "zone",
           "threads"_a = 0, "Verdict codes (uint8) at (n, rank) states, or one Verdict")
      .def(
          "joint_state",
          [](const Zone& z, const Pose& ego, const Pose& object, const Frame& reference) {
            const std::vector<double> s = z.joint_state(ego, object, reference);
            return py::array_t<double>(py::ssize_t(s.size()), s.data());
          },
          "ego"_a, "object"_a, "reference"_a,
          "the zone's coordinates of an object seen from the ego (world poses)");
  m.def("compute", &compute, "scenario"_a, "out"_a, "baseline"_a = true, "threads"_a = 0,
        "progress"_a = nullptr, "log"_a = nullptr, "resume"_a = false, "checkpoint_every"_a = 300.0,
        "accuracy"_a = "", "memory_per_rank_mib"_a = 0.0,
        "computes a scenario's zone into the file `out` (as `hjzones compute`) and opens it; "
        "progress(phase, time, horizon) after each step, log(line) for each line of its report; "
        "stopped (Ctrl-C), it leaves OUT.checkpoint for resume=True; memory_per_rank_mib > 0 "
        "refuses a plan needing more (as --memory-per-rank)");
  bind_scene(m);
  bind_verification(m);
}
