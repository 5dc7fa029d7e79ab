#include "hjzones/scene.hpp"

#include <cmath>
#include <set>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include <fmt/format.h>

#include "hjzones/maneuvers.hpp"
#include "hjzones/road.hpp"
#include "io/text_file.hpp"

namespace hjzones {
namespace {

// The planning problem's vehicle following its lane from its initial state.
SceneEgo lane_following_ego(const Scene& scene, const PlanningProblem& pp) {
  SceneEgo ego;
  ego.first_step = pp.step;
  ego.poses.push_back(pp.initial);
  const int last = std::max(scene.last_step(), pp.step);
  const double v = pp.initial.speed;
  ego.description = fmt::format(
      "planning problem {}: its initial state, then following its lane at {:g} m/s", pp.id, v);
  const Lanelet* lane = lane_of(scene, pp.initial);
  if (!lane) {  // no road: straight on at the initial heading
    for (int k = pp.step + 1; k <= last; ++k) {
      const double t = (k - pp.step) * scene.time_step;
      ego.poses.push_back({pp.initial.x + v * t * std::cos(pp.initial.heading),
                           pp.initial.y + v * t * std::sin(pp.initial.heading), pp.initial.heading,
                           v});
    }
    ego.description += " (no lanelets: straight on)";
    return ego;
  }
  const Polyline start_line = centre_line(*lane);
  const PolylinePoint start = nearest_point(start_line, pp.initial.x, pp.initial.y);
  // The initial offset to the left of the centre line, kept.
  const double offset = to_frame({start.x, start.y, start.heading}, pp.initial.x, pp.initial.y)[1];
  const Polyline path = lane_path(scene, *lane, start.arc + v * (last - pp.step) * scene.time_step);
  for (int k = pp.step + 1; k <= last; ++k) {
    const PolylinePoint p = point_at(path, start.arc + v * (k - pp.step) * scene.time_step);
    const std::array<double, 2> at = from_frame({p.x, p.y, p.heading}, 0.0, offset);
    ego.poses.push_back({at[0], at[1], p.heading, v});
  }
  return ego;
}

SceneEgo obstacle_ego(const SceneObstacle& o, std::string description) {
  return {o.id, std::move(description), o.length, o.width, o.first_step, o.poses};
}

}  // namespace

std::string_view to_string(SceneClass c) {
  switch (c) {
    case SceneClass::Zone:
      return "zone";
    case SceneClass::BaselineOnly:
      return "baseline_only";
    case SceneClass::Neither:
      return "neither";
    case SceneClass::OffGrid:
      return "off_grid";
  }
  throw std::invalid_argument("unknown SceneClass");
}

SceneEgo scene_ego(const Scene& scene, long obstacle_id) {
  if (obstacle_id > 0) {
    const SceneObstacle* o = scene.obstacle(obstacle_id);
    if (!o)
      throw std::runtime_error(
          fmt::format("{}: --ego {}: no obstacle has this id", scene.path, obstacle_id));
    if (o->is_static)
      throw std::runtime_error(fmt::format("{}: --ego {}: a static obstacle cannot do a maneuver",
                                           scene.path, obstacle_id));
    return obstacle_ego(*o, fmt::format("obstacle {} (its recorded trajectory)", o->id));
  }
  if (scene.planning_problems.empty())
    throw std::runtime_error(fmt::format(
        "{}: no planning problem to take the ego from; name an obstacle with --ego", scene.path));
  const PlanningProblem& pp = scene.planning_problems.front();
  for (const SceneObstacle& o : scene.obstacles)
    if (!o.is_static && o.first_step == pp.step &&
        std::hypot(o.poses[0].x - pp.initial.x, o.poses[0].y - pp.initial.y) <= 0.1)
      return obstacle_ego(o, fmt::format("planning problem {}: obstacle {} starts at its initial "
                                         "state (its recorded trajectory)",
                                         pp.id, o.id));
  return lane_following_ego(scene, pp);
}

void SceneOptions::validate() const {
  check_margin(margin, "SceneOptions.margin");
  team_size(threads, "SceneOptions");
}

std::vector<SceneRow> evaluate_scene(const Zone& zone, const Scene& scene, const SceneEgo& ego,
                                     const SceneOptions& options) {
  options.validate();
  const FrameReference reference = frame_reference(zone.scenario().maneuver);
  if (reference == FrameReference::EgoLane && scene.lanelets.empty())
    throw std::runtime_error(
        fmt::format("{}: the {} measures in the ego's lane, and the scene has no lanelets",
                    scene.path, maneuver_title(zone.scenario().maneuver)));
  std::vector<SceneRow> rows;
  for (std::size_t k = 0; k < ego.poses.size(); ++k) {
    const int step = ego.first_step + int(k);
    const Pose& e = ego.poses[k];
    const Frame frame = maneuver_frame(
        reference, e, reference == FrameReference::EgoLane ? lane_frame(scene, e) : std::nullopt);
    for (const SceneObstacle& o : scene.obstacles) {
      if (o.id == ego.obstacle_id) continue;
      const std::optional<Pose> p = o.at(step);
      if (!p) continue;
      rows.push_back(
          {step, o.id, e, *p, frame, zone.joint_state(e, *p, frame), 0, 0, SceneClass::OffGrid});
    }
  }
  std::sort(rows.begin(), rows.end(), [](const SceneRow& a, const SceneRow& b) {
    return a.step != b.step ? a.step < b.step : a.object < b.object;
  });

  const std::size_t d = std::size_t(zone.rank()), n = rows.size();
  std::vector<double> states(n * d), values(n), baseline(n, std::nan(""));
  for (std::size_t i = 0; i < n; ++i)
    std::copy(rows[i].joint.begin(), rows[i].joint.end(), states.begin() + std::ptrdiff_t(i * d));
  zone.value(states, values, ZoneDataset::Zone, options.threads);
  if (zone.has_baseline()) zone.value(states, baseline, ZoneDataset::Baseline, options.threads);
  for (std::size_t i = 0; i < n; ++i) {
    SceneRow& r = rows[i];
    r.value = values[i];
    r.baseline_value = baseline[i];
    const ZoneVerdict z = verdict_of(r.value, options.margin);
    const ZoneVerdict b = verdict_of(r.baseline_value, options.margin);
    if (z == ZoneVerdict::OffGrid) r.off_grid_axis = zone.off_grid_axis(r.joint);
    r.kind = z == ZoneVerdict::OffGrid  ? SceneClass::OffGrid
             : z == ZoneVerdict::Inside ? SceneClass::Zone
             : b == ZoneVerdict::Inside ? SceneClass::BaselineOnly
                                        : SceneClass::Neither;
  }
  return rows;
}

SceneCounts count_classes(const std::vector<SceneRow>& rows, int rank) {
  SceneCounts c;
  c.off_grid_by_axis.assign(std::size_t(rank), 0);
  std::set<int> steps;
  std::set<long> objects;
  for (const SceneRow& r : rows) {
    ++c.rows;
    steps.insert(r.step);
    objects.insert(r.object);
    switch (r.kind) {
      case SceneClass::Zone:
        ++c.zone;
        break;
      case SceneClass::BaselineOnly:
        ++c.baseline_only;
        break;
      case SceneClass::Neither:
        ++c.neither;
        break;
      case SceneClass::OffGrid:
        ++c.off_grid;
        break;
    }
    if (r.off_grid_axis >= 0 && r.off_grid_axis < rank)
      ++c.off_grid_by_axis[std::size_t(r.off_grid_axis)];
  }
  c.steps = int(steps.size());
  c.objects = int(objects.size());
  return c;
}

void write_scene_csv(const std::string& path, const Zone& zone, const Scene& scene,
                     const std::vector<SceneRow>& rows) {
  auto number = [](double v) { return std::isnan(v) ? std::string() : fmt::format("{:.9g}", v); };
  const std::vector<std::string> names = zone.axis_names();
  auto fill = [&](std::FILE* f) {
    fmt::print(f,
               "step,time,object,type,x,y,heading,speed,ego_x,ego_y,ego_heading,ego_speed,"
               "frame_x,frame_y,frame_heading,{},value,baseline_value,class,off_grid_axis\n",
               fmt::join(names, ","));
    for (const SceneRow& r : rows) {
      const Pose &o = r.object_pose, &e = r.ego;
      fmt::print(f, "{},{:.6g},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},",
                 r.step, r.step * scene.time_step, r.object, scene.obstacle(r.object)->type, o.x,
                 o.y, o.heading, o.speed, e.x, e.y, e.heading, e.speed);
      fmt::print(f, "{:.9g},{:.9g},{:.9g},", r.reference.x, r.reference.y, r.reference.heading);
      for (double z : r.joint) fmt::print(f, "{:.9g},", z);
      fmt::print(f, "{},{},{},{}\n", number(r.value), number(r.baseline_value), to_string(r.kind),
                 r.off_grid_axis >= 0 ? names[std::size_t(r.off_grid_axis)] : "");
    }
  };
  if (path == "-")
    fill(stdout);
  else
    detail::write_text_atomically(path, fill);
}

}  // namespace hjzones
