#include "hjzones/zones.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/detail/zone_engine.hpp"
#include "hjzones/maneuver_models.hpp"
#include "hjzones/resources.hpp"

namespace hjzones {

std::string_view to_string(ConvolutionMethod m) {
  return m == ConvolutionMethod::Fused ? "fused" : "sweep";
}

ConvolutionMethod parse_method(std::string_view s) {
  if (s == "fused") return ConvolutionMethod::Fused;
  if (s == "sweep") return ConvolutionMethod::Sweep;
  throw std::invalid_argument(fmt::format("method '{}' is not one of fused|sweep", s));
}

void ZoneOptions::validate() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument("zone options: " + m); };
  if (!(horizon > 0) || !std::isfinite(horizon))
    fail(fmt::format("horizon = {} must be a finite number > 0", horizon));
  if (sweep_collision_times < 1 || sweep_collision_times > max_sweep_collision_times)
    fail(fmt::format("sweep_collision_times = {} must be in [1, {}]", sweep_collision_times,
                     max_sweep_collision_times));
  if (ego_snapshots < 2 || ego_snapshots > max_ego_snapshots)
    fail(fmt::format("ego_snapshots = {} must be in [2, {}]", ego_snapshots, max_ego_snapshots));
  if (joint_max_steps < 0) fail(fmt::format("joint_max_steps = {} must be >= 0", joint_max_steps));
  if (!(checkpoint_every_seconds >= 0))
    fail(fmt::format("checkpoint_every_seconds = {} must be >= 0", checkpoint_every_seconds));
  solver.validate();
}

ZoneOptions zone_options(const Scenario& s) {
  ZoneOptions o;
  o.horizon = s.horizon;
  o.completion = s.completion;
  o.sweep_collision_times = s.sweep_collision_times;
  o.ego_snapshots = s.ego_snapshots;
  o.solver = s.solver;
  return o;
}

void check_zone_plan(const ZonePlan& p, const ZoneOptions& o) {
  check_fits_in_memory(p.peak_bytes, fmt::format("the zone computation on {} joint and {} ego "
                                                 "grid points",
                                                 p.joint_points, p.ego_points));
  const double limit = o.solver.step_limit;
  auto check = [&](double steps, double dt, const char* what) {
    if (!(steps <= limit))
      throw std::invalid_argument(fmt::format(
          "the {} needs about {:.3g} steps (CFL step dt = {:.3g} s), more than step_limit = "
          "{:.0f}; check the horizon, speed, steering and cfl values, or raise the limit "
          "(--step-limit, or solver.step_limit in the scenario)",
          what, steps, dt, limit));
  };
  check(p.ego_steps, p.ego_dt, "ego maneuver solve");
  check(p.zone_steps, p.joint_dt,
        o.method == ConvolutionMethod::Fused ? "zone solve" : "sweep's K solves");
  check(p.baseline_steps, p.joint_dt, "baseline solve");
}

namespace {

template <class F>
auto with_engine(const Scenario& scenario, const ZoneOptions& options, F&& f) {
  scenario.validate();
  options.validate();
  // Before the engine's per-axis tables: a zone holds at least two joint-grid arrays.
  double points = 1;
  for (const Axis& a : scenario.axes) points *= a.points;
  check_fits_in_memory(8 * points,
                       fmt::format("the zone computation on {:.4g} grid points", points));
  if (scenario.maneuver == Maneuver::LaneChange) {
    const LaneChangeModel model(scenario);
    detail::ZoneEngine<LaneChangeModel> engine(model, scenario.axes, options);
    return f(engine);
  }
  const TurnModel model(scenario);
  detail::ZoneEngine<TurnModel> engine(model, scenario.axes, options);
  return f(engine);
}

}  // namespace

ZonePlan plan_zone(const Scenario& scenario, const ZoneOptions& options) {
  return with_engine(scenario, options, [](const auto& engine) { return engine.plan(); });
}

ZoneValues compute_zone(const Scenario& scenario, const ZoneOptions& options) {
  return with_engine(scenario, options, [&](auto& engine) {
    check_zone_plan(engine.plan(), options);
    return engine.run();
  });
}

double zone_fraction(std::span<const float> v) {
  std::int64_t inside = 0;
  for (float x : v) inside += x <= 0;
  return v.empty() ? 0.0 : double(inside) / double(v.size());
}

std::vector<BoundaryContact> boundary_contacts(const std::vector<Axis>& axes,
                                               std::span<const float> values,
                                               const std::vector<std::string>& physical) {
  const std::vector<std::int64_t> stride = row_major_strides(axes);
  std::vector<BoundaryContact> out;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (axes[k].periodic ||
        std::find(physical.begin(), physical.end(), axes[k].name) != physical.end())
      continue;
    std::int64_t lo = 0, hi = 0;
    for (std::size_t f = 0; f < values.size(); ++f) {
      const std::int64_t i = std::int64_t(f) / stride[k] % axes[k].points;
      if (values[f] > 0) continue;
      lo += i == 0;
      hi += i == axes[k].points - 1;
    }
    if (lo) out.push_back({axes[k].name, false, lo});
    if (hi) out.push_back({axes[k].name, true, hi});
  }
  return out;
}

}  // namespace hjzones
