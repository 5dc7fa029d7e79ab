#include "hjzones/perception.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include <fmt/format.h>

#include "hjzones/maneuvers.hpp"
#include "hjzones/output_file.hpp"
#include "hjzones/road.hpp"

namespace hjzones {
namespace {

double distance(const Pose& a, const Pose& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

// One-to-one matches, nearest pairs first: matched[i] is the detection of object i, or -1.
std::vector<int> match(const PerceptionFrame& f, double radius) {
  struct Pair {
    double d;
    int object, detection;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < f.objects.size(); ++i)
    for (std::size_t j = 0; j < f.detections.size(); ++j) {
      const double d = distance(f.objects[i].pose, f.detections[j].pose);
      if (d <= radius) pairs.push_back({d, int(i), int(j)});
    }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> matched(f.objects.size(), -1);
  std::vector<char> taken(f.detections.size(), 0);
  for (const Pair& p : pairs)
    if (matched[std::size_t(p.object)] < 0 && !taken[std::size_t(p.detection)]) {
      matched[std::size_t(p.object)] = p.detection;
      taken[std::size_t(p.detection)] = 1;
    }
  return matched;
}

}  // namespace

void DetectorOptions::validate() const {
  auto check = [](bool ok, const char* field, const char* constraint, double v) {
    if (!ok)
      throw std::invalid_argument(
          fmt::format("detector options: {} = {} must be {}", field, v, constraint));
  };
  check(miss_rate >= 0 && miss_rate <= 1, "miss_rate", "in [0, 1]", miss_rate);
  check(range > 0 && std::isfinite(range), "range", "a finite number > 0", range);
  check(position_noise >= 0 && std::isfinite(position_noise), "position_noise", ">= 0",
        position_noise);
  check(heading_noise >= 0 && std::isfinite(heading_noise), "heading_noise", ">= 0", heading_noise);
  check(speed_noise >= 0 && std::isfinite(speed_noise), "speed_noise", ">= 0", speed_noise);
  check(false_alarms >= 0 && false_alarms <= 1e4, "false_alarms", "in [0, 10000]", false_alarms);
  check(false_alarm_speed >= 0 && std::isfinite(false_alarm_speed), "false_alarm_speed", ">= 0",
        false_alarm_speed);
}

std::string DetectorOptions::describe() const {
  return fmt::format(
      "simulated: miss rate {} rising to 1 at {} m, noise {} m / {} rad / {} m/s, {} false alarms "
      "per frame (speeds up to {} m/s), seed {}",
      miss_rate, range, position_noise, heading_noise, speed_noise, false_alarms, false_alarm_speed,
      seed);
}

FramesFile simulate_frames(const Scene& scene, const SceneEgo& ego, const DetectorOptions& o) {
  o.validate();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  std::poisson_distribution<int> alarms(o.false_alarms > 0 ? o.false_alarms : 1);
  FramesFile file;
  file.source = fmt::format("{} ({}), ego: {}", scene.path, scene.benchmark_id, ego.description);
  file.detector = o.describe();
  for (std::size_t k = 0; k < ego.poses.size(); ++k) {
    PerceptionFrame f;
    f.step = ego.first_step + int(k);
    f.time = f.step * scene.time_step;
    f.ego = ego.poses[k];
    f.lane = lane_frame(scene, f.ego);
    for (const SceneObstacle& ob : scene.obstacles) {
      if (ob.id == ego.obstacle_id) continue;
      const std::optional<Pose> p = ob.at(f.step);
      if (!p) continue;
      f.objects.push_back({ob.id, *p});
      // Every object draws the same numbers, detected or not: one object's fate does not shift
      // another's noise.
      const double miss = unit(rng), nx = gauss(rng), ny = gauss(rng), nh = gauss(rng),
                   nv = gauss(rng);
      const double p_miss =
          o.miss_rate + (1 - o.miss_rate) * std::min(distance(*p, f.ego) / o.range, 1.0);
      if (miss < p_miss) continue;
      f.detections.push_back({long(f.detections.size()),
                              {p->x + o.position_noise * nx, p->y + o.position_noise * ny,
                               wrap_angle(p->heading + o.heading_noise * nh),
                               std::max(0.0, p->speed + o.speed_noise * nv)}});
    }
    const int n_alarms = o.false_alarms > 0 ? alarms(rng) : 0;
    for (int a = 0; a < n_alarms; ++a) {
      const double r = o.range * std::sqrt(unit(rng)), phi = 2 * std::numbers::pi * unit(rng);
      const double heading = wrap_angle(2 * std::numbers::pi * unit(rng));
      const double speed = o.false_alarm_speed * unit(rng);
      f.detections.push_back(
          {long(f.detections.size()),
           {f.ego.x + r * std::cos(phi), f.ego.y + r * std::sin(phi), heading, speed}});
    }
    file.frames.push_back(std::move(f));
  }
  return file;
}

std::size_t FramesFile::objects() const {
  std::size_t n = 0;
  for (const PerceptionFrame& f : frames) n += f.objects.size();
  return n;
}

std::size_t FramesFile::detections() const {
  std::size_t n = 0;
  for (const PerceptionFrame& f : frames) n += f.detections.size();
  return n;
}

FramesFile write_simulated_frames(const std::string& scenario, long ego,
                                  const DetectorOptions& options, const std::string& out,
                                  std::string_view out_name) {
  options.validate();
  check_output_file(out, out_name, {scenario});
  const Scene scene = read_commonroad(scenario);
  FramesFile frames = simulate_frames(scene, scene_ego(scene, ego), options);
  write_frames(out, frames);
  return frames;
}

double DetectionCounts::recall() const {
  return objects ? double(matched) / double(objects) : std::numeric_limits<double>::quiet_NaN();
}
double DetectionCounts::precision() const {
  const std::int64_t n = matched + false_alarms;
  return n ? double(matched) / double(n) : std::numeric_limits<double>::quiet_NaN();
}

void FilterOptions::validate() const {
  auto positive = [](double v, const char* field) {
    if (!(v > 0 && std::isfinite(v)))
      throw std::invalid_argument(
          fmt::format("FilterOptions.{} = {} must be a finite number > 0 (m)", field, v));
  };
  positive(match_radius, "match_radius");
  positive(radius, "radius");
  check_margin(margin, "FilterOptions.margin");
  team_size(threads, "FilterOptions");
}

PerceptionMetrics evaluate_perception(const Zone& zone, const FramesFile& file,
                                      const FilterOptions& o) {
  o.validate();
  const FrameReference where = frame_reference(zone.scenario().maneuver);
  const bool lane = where == FrameReference::EgoLane;

  // Every object's and every detection's joint state, queried in two batches.
  const std::size_t d = std::size_t(zone.rank());
  std::vector<double> states;
  for (const PerceptionFrame& f : file.frames) {
    if (lane && !f.lane)
      throw std::runtime_error(
          fmt::format("frame at step {} has no \"lane\"; the {} zone measures in the ego's lane",
                      f.step, maneuver_title(zone.scenario().maneuver)));
    const Frame reference = maneuver_frame(where, f.ego, f.lane);
    for (const auto* list : {&f.objects, &f.detections})
      for (const PerceivedObject& p : *list) {
        const std::vector<double> z = zone.joint_state(f.ego, p.pose, reference);
        states.insert(states.end(), z.begin(), z.end());
      }
  }
  const std::size_t n = states.size() / d;
  std::vector<double> value(n), baseline(n, std::numeric_limits<double>::quiet_NaN());
  zone.value(states, value, ZoneDataset::Zone, o.threads);
  if (zone.has_baseline()) zone.value(states, baseline, ZoneDataset::Baseline, o.threads);

  PerceptionMetrics m;
  m.frames = int(file.frames.size());
  std::size_t row = 0;
  for (const PerceptionFrame& f : file.frames) {
    const std::vector<int> matched = match(f, o.match_radius);
    std::vector<char> is_match(f.detections.size(), 0);
    for (int j : matched)
      if (j >= 0) is_match[std::size_t(j)] = 1;
    // Which subsets a pose (the next row of values) is in.
    struct Membership {
      bool zone, baseline, radius;
    };
    auto membership = [&](const Pose& p) {
      const std::size_t i = row++;
      const bool off = verdict_of(value[i], o.margin) == ZoneVerdict::OffGrid;
      return std::pair{Membership{verdict_of(value[i], o.margin) == ZoneVerdict::Inside,
                                  verdict_of(baseline[i], o.margin) == ZoneVerdict::Inside,
                                  distance(p, f.ego) <= o.radius},
                       off};
    };
    auto count = [](DetectionCounts& c, bool in, bool object, bool hit) {
      if (!in) return;
      if (object)
        ++c.objects, c.matched += hit;
      else
        c.false_alarms += !hit;
    };
    for (std::size_t i = 0; i < f.objects.size(); ++i) {
      const auto [in, off] = membership(f.objects[i].pose);
      const bool hit = matched[i] >= 0;
      m.off_grid += off;
      count(m.all, true, true, hit);
      count(m.zone, in.zone, true, hit);
      count(m.baseline, in.baseline, true, hit);
      count(m.radius, in.radius, true, hit);
    }
    for (std::size_t j = 0; j < f.detections.size(); ++j) {
      const auto [in, off] = membership(f.detections[j].pose);
      const bool hit = is_match[j];
      count(m.all, true, false, hit);
      count(m.zone, in.zone, false, hit);
      count(m.baseline, in.baseline, false, hit);
      count(m.radius, in.radius, false, hit);
    }
  }
  return m;
}

}  // namespace hjzones
