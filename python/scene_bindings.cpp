// The module's traffic-scene and perception functions (scene.hpp, perception.hpp): a zone's
// verdicts on a CommonRoad scenario as numpy columns, perception frames simulated from one, and
// detection metrics of a frames file.
#include "scene_bindings.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <string>
#include <vector>

#include "hjzones/commonroad.hpp"
#include "hjzones/perception.hpp"
#include "hjzones/scene.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace hjzones {
namespace {

template <class T, class F>
py::array_t<T> column(const std::vector<SceneRow>& rows, F get) {
  py::array_t<T> c(py::ssize_t(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) c.mutable_at(py::ssize_t(i)) = T(get(rows[i]));
  return c;
}

// The columns of `hjzones scene`'s CSV table, each a numpy array (str lists for the names), so
// that pandas.DataFrame(hjzones.scene(...)) is that table.
py::dict scene(const Zone& zone, const std::string& scenario, long ego, double margin,
               int threads) {
  const Scene sc = read_commonroad(scenario);
  const SceneEgo e = scene_ego(sc, ego);
  std::vector<SceneRow> rows;
  {
    py::gil_scoped_release release;
    rows = evaluate_scene(zone, sc, e, {ego, margin, threads});
  }
  const std::vector<std::string> names = zone.axis_names();
  py::dict d;
  d["step"] = column<int>(rows, [](const SceneRow& r) { return r.step; });
  d["time"] = column<double>(rows, [&](const SceneRow& r) { return r.step * sc.time_step; });
  d["object"] = column<long>(rows, [](const SceneRow& r) { return r.object; });
  std::vector<std::string> type, kind, axis;
  for (const SceneRow& r : rows) {
    type.push_back(sc.obstacle(r.object)->type);
    kind.emplace_back(to_string(r.kind));
    axis.push_back(r.off_grid_axis >= 0 ? names[std::size_t(r.off_grid_axis)] : "");
  }
  d["type"] = type;
  auto poses = [&](const char* prefix, Pose SceneRow::*p) {
    const std::string s = prefix;
    d[py::str(s + "x")] = column<double>(rows, [&](const SceneRow& r) { return (r.*p).x; });
    d[py::str(s + "y")] = column<double>(rows, [&](const SceneRow& r) { return (r.*p).y; });
    d[py::str(s + "heading")] =
        column<double>(rows, [&](const SceneRow& r) { return (r.*p).heading; });
    d[py::str(s + "speed")] = column<double>(rows, [&](const SceneRow& r) { return (r.*p).speed; });
  };
  poses("", &SceneRow::object_pose);
  poses("ego_", &SceneRow::ego);
  d["frame_x"] = column<double>(rows, [](const SceneRow& r) { return r.reference.x; });
  d["frame_y"] = column<double>(rows, [](const SceneRow& r) { return r.reference.y; });
  d["frame_heading"] = column<double>(rows, [](const SceneRow& r) { return r.reference.heading; });
  for (std::size_t k = 0; k < names.size(); ++k)
    d[py::str(names[k])] = column<double>(rows, [&](const SceneRow& r) { return r.joint[k]; });
  d["value"] = column<double>(rows, [](const SceneRow& r) { return r.value; });
  d["baseline_value"] = column<double>(rows, [](const SceneRow& r) { return r.baseline_value; });
  d["class"] = kind;
  d["off_grid_axis"] = axis;
  return d;
}

py::dict counts(const DetectionCounts& c) {
  return py::dict("objects"_a = c.objects, "matched"_a = c.matched,
                  "false_alarms"_a = c.false_alarms, "recall"_a = c.recall(),
                  "precision"_a = c.precision());
}

// `hjzones filter`'s report as a dict: per subset (all, zone, baseline, radius) its counts,
// recall and precision (NaN where undefined).
py::dict filter(const Zone& zone, const std::string& frames, double match_radius, double radius,
                double margin, int threads) {
  const FramesFile f = read_frames(frames);
  PerceptionMetrics m;
  {
    py::gil_scoped_release release;
    m = evaluate_perception(zone, f, {match_radius, radius, margin, threads});
  }
  return py::dict("frames"_a = m.frames, "off_grid"_a = m.off_grid, "all"_a = counts(m.all),
                  "zone"_a = counts(m.zone), "baseline"_a = counts(m.baseline),
                  "radius"_a = counts(m.radius), "source"_a = f.source, "detector"_a = f.detector);
}

// `hjzones frames`: perception frames of a CommonRoad scenario from the simulated detector,
// written to `out`; what it wrote, counted.
py::dict frames(const std::string& scenario, const std::string& out, long ego, double miss_rate,
                double range, double detector_noise, double heading_noise, double speed_noise,
                double false_alarms, std::uint64_t seed) {
  DetectorOptions d;
  d.miss_rate = miss_rate, d.range = range, d.position_noise = detector_noise;
  d.heading_noise = heading_noise, d.speed_noise = speed_noise, d.false_alarms = false_alarms;
  d.seed = seed;
  FramesFile f;
  {
    py::gil_scoped_release release;
    f = write_simulated_frames(scenario, ego, d, out, "out");
  }
  return py::dict("frames"_a = f.frames.size(), "objects"_a = f.objects(),
                  "detections"_a = f.detections(), "source"_a = f.source,
                  "detector"_a = f.detector);
}

}  // namespace

void bind_scene(py::module_& m) {
  m.def("scene", &scene, "zone"_a, "scenario"_a, "ego"_a = 0, "margin"_a = 0.0, "threads"_a = 0,
        "a zone's verdict for every object at every step of a CommonRoad scenario (ego: an "
        "obstacle id, 0: the planning problem's vehicle): a dict of columns, those of `hjzones "
        "scene`'s table");
  const DetectorOptions d;
  m.def("frames", &frames, "scenario"_a, "out"_a, "ego"_a = 0, "miss_rate"_a = d.miss_rate,
        "range"_a = d.range, "detector_noise"_a = d.position_noise,
        "heading_noise"_a = d.heading_noise, "speed_noise"_a = d.speed_noise,
        "false_alarms"_a = d.false_alarms, "seed"_a = d.seed,
        "perception frames (JSON Lines) of a CommonRoad scenario from the simulated detector, "
        "written to `out` as `hjzones frames` writes them; their counts as a dict");
  m.def("filter", &filter, "zone"_a, "frames"_a, "match_radius"_a = 2.0, "radius"_a = 50.0,
        "margin"_a = 0.0, "threads"_a = 0,
        "detection recall and precision of a frames file (JSON Lines) over all objects, the "
        "zone's, the baseline's and those within `radius`: `hjzones filter`'s report as a dict");
}

}  // namespace hjzones
