// The temporal convolution and the zones' ordering properties on small grids. The ZoneSolves
// suite solves grids of about 10^5 nodes several times per test, 20-40 times slower under the
// sanitizers: the sanitizer job skips it (.ci/run), the Zones suite runs the same code there.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "grid_samples.hpp"
#include "hjzones/compute_job.hpp"
#include "hjzones/interpolate.hpp"
#include "hjzones/maneuvers.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/value_file.hpp"
#include "hjzones/zone_file.hpp"
#include "hjzones/zones.hpp"

namespace hjzones {
namespace {

constexpr double pi = std::numbers::pi;

// A small turn scenario: the ego already part-way through the turn, so it can finish it
// within a short horizon.
Scenario small_turn(double horizon = 1.5, double r_col = 2.5) {
  Scenario s;
  s.maneuver = maneuvers::Turn{};
  s.horizon = horizon;
  s.collision_radius = r_col;
  s.ego.speed_max = s.contender.speed_max = 10;
  s.axes = {{"x_R", "m", -24, 24, 13, false},     {"y_R", "m", -24, 24, 13, false},
            {"psi_E", "rad", 0.6, 2.0, 8, false}, {"psi_C", "rad", -pi, pi, 8, true},
            {"v_E", "m/s", 0, 10, 5, false},      {"v_C", "m/s", 0, 10, 5, false}};
  s.solver.scheme = SpatialScheme::Upwind1;
  s.solver.rk_order = 1;
  s.ego_snapshots = 50;
  // Sampled at the nodes: CellMarginAndBufferOnlyGrowTheZone covers the sound sampling.
  s.cell_margin = false;
  s.ego_refinement = 1;
  return s;
}

// A smaller turn as a scenario file's text, its lowest accuracy: a zone file in a second.
constexpr const char* small_turn_file = R"([scenario]
maneuver = "turn"
horizon = 0.5
[grid.x_R]
points = 9
[grid.y_R]
points = 9
[grid.psi_C]
points = 6
[grid.v_E]
points = 3
[grid.v_C]
points = 3
[solver]
accuracy = "low"
ego_snapshots = 10
)";

// Orderings that hold exactly for a monotone scheme (upwind + RK1, no inflow through the faces:
// every ghost is a grid value), up to float rounding.
double order_tolerance(const Scenario&, std::size_t, double v) {
  return 1e-5 * (1 + std::abs(v));
}

ZoneValues compute(Scenario s, ConvolutionMethod m, bool baseline, int k = 10) {
  s.sweep_collision_times = k;
  ZoneOptions o;
  o.method = m;
  o.baseline = baseline;
  return compute_zone(s, o);
}

// With the sweep's collision times on the fused solve's step times (K = steps, horizon a
// whole number of steps), the fused value is the sweep's up to the scheme's nonlinearity:
// for a monotone scheme S(min(a, b)) <= min(S a, S b), so W <= V_sweep (to rounding).
TEST(ZoneSolves, FusedMatchesDenseSweepAndIsNeverLessComplete) {
  Scenario s = small_turn();
  s.axes = {{"x_R", "m", -16, 16, 9, false},      {"y_R", "m", -16, 16, 9, false},
            {"psi_E", "rad", 1.0, 2.0, 6, false}, {"psi_C", "rad", -pi, pi, 6, true},
            {"v_E", "m/s", 0, 10, 4, false},      {"v_C", "m/s", 0, 10, 4, false}};
  const double dt = compute(s, ConvolutionMethod::Fused, false).summary.zone.dt;
  const int steps = 24;
  s.horizon = steps * dt;
  const ZoneValues fused = compute(s, ConvolutionMethod::Fused, false);
  const ZoneValues dense = compute(s, ConvolutionMethod::Sweep, false, steps);
  const ZoneValues coarse = compute(s, ConvolutionMethod::Sweep, false, 4);
  ASSERT_EQ(fused.summary.reason, StopReason::ReachedHorizon);
  EXPECT_EQ(fused.summary.zone_solves, 1);
  EXPECT_EQ(fused.summary.zone.steps, steps);
  EXPECT_EQ(dense.summary.zone_solves, steps);
  double max_diff = 0;
  for (std::size_t i = 0; i < fused.zone.size(); ++i) {
    const double tol = order_tolerance(s, i, dense.zone[i]);
    ASSERT_LE(fused.zone[i], dense.zone[i] + tol) << i;
    ASSERT_LE(dense.zone[i], coarse.zone[i] + tol) << i;  // more collision times: larger zone
    max_diff = std::max(max_diff, double(dense.zone[i] - fused.zone[i]));
  }
  EXPECT_LT(max_diff, 4.0);  // the grid spacing in x_R, y_R
  EXPECT_GT(zone_fraction(fused.zone), 0.005);
  EXPECT_GE(zone_fraction(fused.zone), zone_fraction(coarse.zone));
}

TEST(ZoneSolves, ManeuverZoneInsideBaselineAndGrowsWithHorizonAndRadius) {
  const Scenario s = small_turn();
  const ZoneValues z = compute(s, ConvolutionMethod::Fused, true);
  ASSERT_EQ(z.baseline.size(), z.zone.size());
  for (std::size_t i = 0; i < z.zone.size(); ++i)
    // The baseline has a grid of its own: its values are interpolated in psi_E onto these nodes.
    ASSERT_GE(z.zone[i], z.baseline[i] - 0.25) << i;  // 7 cm seen, on 4 m and 0.2 rad spacings
  EXPECT_LT(zone_fraction(z.zone), zone_fraction(z.baseline));

  const ZoneValues longer = compute(small_turn(2.0), ConvolutionMethod::Fused, false);
  const ZoneValues wider = compute(small_turn(1.5, 4.0), ConvolutionMethod::Fused, false);
  for (std::size_t i = 0; i < z.zone.size(); ++i) {
    if (z.zone[i] <= 0) {
      ASSERT_LE(longer.zone[i], 1e-4) << i;  // zone(T) within zone(T')
    }
    ASSERT_LE(wider.zone[i], z.zone[i] + order_tolerance(s, i, z.zone[i])) << i;  // larger r_col
  }
  EXPECT_GT(zone_fraction(longer.zone), zone_fraction(z.zone));
  EXPECT_GT(zone_fraction(wider.zone), zone_fraction(z.zone));
}

// The sampling margins only ever add states: the collision cell margin widens r_col by half the
// cell's (x_R, y_R) diagonal, and the zone grows with it and with the safety buffer. With the
// Godunov flux on upwind1 + RK1 the scheme is monotone, so the zones nest exactly.
TEST(ZoneSolves, CellMarginAndBufferOnlyGrowTheZone) {
  Scenario s = small_turn();
  s.solver.dissipation = Dissipation::Godunov;
  s.ego_refinement = 4;
  const ZoneValues plain = compute(s, ConvolutionMethod::Fused, false);
  Scenario m = s;
  m.cell_margin = true;
  EXPECT_DOUBLE_EQ(m.zone_collision_radius(), 2.5 + std::hypot(4.0, 4.0) / 2);
  const ZoneValues margin = compute(m, ConvolutionMethod::Fused, false);
  m.safety_buffer = 1.0;
  EXPECT_DOUBLE_EQ(m.zone_collision_radius(), 3.5 + std::hypot(4.0, 4.0) / 2);
  const ZoneValues buffered = compute(m, ConvolutionMethod::Fused, false);
  for (std::size_t i = 0; i < plain.zone.size(); ++i) {
    ASSERT_LE(margin.zone[i], plain.zone[i] + 1e-5) << i;
    ASSERT_LE(buffered.zone[i], margin.zone[i] + 1e-5) << i;
  }
  EXPECT_GT(zone_fraction(margin.zone), zone_fraction(plain.zone));
  EXPECT_GT(zone_fraction(buffered.zone), zone_fraction(margin.zone));
  // A value margin (a calibration's, applied by the scenario key) lowers the zone's values only.
  Scenario v = s;
  v.value_margin = 0.75;
  const ZoneValues lowered = compute(v, ConvolutionMethod::Fused, false);
  for (std::size_t i = 0; i < plain.zone.size(); ++i)
    ASSERT_EQ(lowered.zone[i], float(double(plain.zone[i]) - 0.75)) << i;
}

// A local margin lowers each node by m(z) = a + b max(0, |(x_R, y_R)| - r_col), measured from the
// collision radius alone (the cell margin widens the target, not the clearance); the baseline by
// its own; the file keeps both, and its raw volumes undo them.
TEST(Zones, LocalMarginLowersEachNodeByItsClearance) {
  const std::string grid = small_turn_file;
  const Scenario raw = parse_scenario(grid, "raw.toml");
  const Scenario local = parse_scenario(grid + R"([collision]
value_margin = 1.0
value_margin_per_clearance = 0.1
baseline_value_margin = 0.5
baseline_value_margin_per_clearance = 0.2
)",
                                        "local.toml");
  EXPECT_EQ(local.baseline_margin(), (ValueMargin{0.5, 0.2}));
  ZoneOptions o;
  o.baseline = true;
  const ZoneValues r = compute_zone(raw, o), l = compute_zone(local, o);
  const std::vector<Axis>& a = raw.axes;
  const std::int64_t inner = point_count(a) / (a[0].points * a[1].points);
  for (int i = 0; i < a[0].points; ++i)
    for (int j = 0; j < a[1].points; ++j) {
      const double c =
          std::max(0.0, std::hypot(a[0].coordinate(i), a[1].coordinate(j)) - raw.collision_radius);
      for (std::int64_t k = 0; k < inner; ++k) {
        const std::size_t n = std::size_t((i * a[1].points + j) * inner + k);
        ASSERT_EQ(l.zone[n], float(double(r.zone[n]) - (1.0 + 0.1 * c))) << n;
        ASSERT_EQ(l.baseline[n], float(double(r.baseline[n]) - (0.5 + 0.2 * c))) << n;
      }
    }
  const std::array<double, 6> far{3, 4, 0, 0, 5, 5}, touching{1, 1, 0, 0, 5, 5};
  EXPECT_DOUBLE_EQ(clearance(raw, far), 2.5);
  EXPECT_DOUBLE_EQ(clearance(raw, touching), 0.0);
  std::vector<float> back = l.zone;
  raise_by_margin(local, back, local.zone_margin());
  for (std::size_t n = 0; n < back.size(); ++n) ASSERT_NEAR(back[n], r.zone[n], 1e-5) << n;

  const std::string path =
      (std::filesystem::temp_directory_path() / "hjzones_local_margin_test.h5").string();
  write_zone_file(path, local, "local.toml", o, l);
  const ZoneFile f = read_zone_file(path);
  EXPECT_EQ(f.value_margin, (ValueMargin{1.0, 0.1}));
  EXPECT_EQ(f.baseline_value_margin, (ValueMargin{0.5, 0.2}));
  EXPECT_EQ(f.value_margin.describe(), "1.00 m + 0.1 c");
  const ZoneFileVolume v = read_zone_volume(path);
  EXPECT_DOUBLE_EQ(v.zone, zone_fraction(l.zone));
  EXPECT_DOUBLE_EQ(v.zone_raw, zone_fraction(back));
  EXPECT_GT(v.zone, v.zone_raw);
  std::filesystem::remove(path);
}

// The start slice of a linear V, interpolated between nodes around 0 on two fixed axes: exact.
TEST(Zones, StartSliceFractionInterpolatesAcrossTheFixedAxes) {
  const std::vector<Axis> axes{
      {"a", "", -0.5, 2.5, 4, false}, {"b", "", -2, 2, 5, false}, {"c", "", -0.7, 0.5, 4, false}};
  std::vector<float> v;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 4; ++k)
        v.push_back(float((-2 + j) + 3 * (-0.5 + i) - (-0.7 + 0.4 * k) - 0.5));
  // On a = c = 0: V = b - 0.5 <= 0 at b = -2, -1, 0.
  EXPECT_DOUBLE_EQ(start_slice_fraction(axes, v, {0, 2}), 3.0 / 5);
  EXPECT_TRUE(std::isnan(start_slice_fraction({{"a", "", 0.5, 2.5, 4, false}, axes[1], axes[2]}, v,
                                              {0, 2})));  // 0 off axis a
  // The maneuvers' start axes: psi_E for the turn, y_E and psi_E in the lane frame.
  EXPECT_EQ(start_axes(maneuvers::Turn{}), (std::vector<int>{2}));
  EXPECT_EQ(start_axes(maneuvers::LaneChange{}), (std::vector<int>{1, 3}));
}

TEST(ZoneSolves, HandCheckedContenders) {
  const Scenario s = small_turn();
  const ZoneValues z = compute(s, ConvolutionMethod::Fused, true);
  // Ego at psi_E = 1.4 (0.17 rad, 3.4 m of rail short of the target: 0.34 s at 10 m/s), contender
  // on top of it: a collision now, and the ego can still finish: inside both zones.
  const std::vector<double> overlap = {0, 0, 1.4, 0, 10, 5};
  EXPECT_LT(interpolate(s.axes, z.zone, overlap), 0);
  EXPECT_LT(interpolate(s.axes, z.baseline, overlap), 0);
  // Contender 34 m away, both at rest: in 1.5 s each covers at most 3 * 1.5^2 / 2 = 3.4 m,
  // far short of closing the gap: outside both.
  const std::vector<double> far = {24, 24, 1.4, 0, 0, 0};
  EXPECT_GT(interpolate(s.axes, z.zone, far), 0);
  EXPECT_GT(interpolate(s.axes, z.baseline, far), 0);
  // An ego that cannot finish the turn in time (psi_E = 0.6 needs ~1 rad at <= 10 m/s: 2 s of
  // rail) is outside the maneuver zone even when colliding now, but inside the baseline.
  const std::vector<double> unfinished = {0, 0, 0.6, 0, 0, 5};
  EXPECT_GT(interpolate(s.axes, z.zone, unfinished), 0);
  EXPECT_LT(interpolate(s.axes, z.baseline, unfinished), 0);
}

// A lane-frame maneuver's default scenario on a small monotone grid (upwind + RK1 + global LF),
// sampled at the nodes; v_E nodes 0, 3.75, ..., 15.
Scenario small_lane_frame(const ManeuverSpec& m, double horizon) {
  Scenario s = default_scenario(m);
  s.horizon = horizon;
  s.axes[0] = {"x_R", "m", -20, 20, 11, false};
  s.solver.scheme = SpatialScheme::Upwind1;  // with global LF and RK1: a monotone scheme
  s.solver.rk_order = 1;
  s.solver.dissipation = Dissipation::GlobalLF;
  s.ego_snapshots = 50;
  s.cell_margin = false;
  s.ego_refinement = 1;
  return s;
}

Scenario small_stop(double horizon, double tolerance) {
  maneuvers::EmergencyStop stop;
  stop.lane_tolerance = tolerance;
  Scenario s = small_lane_frame(stop, horizon);
  s.axes[2] = {"y_C", "m", -4, 4, 5, false};
  return s;
}

// Against kinematics: braking at 6 m/s^2 the ego needs (v_E - 0.5) / 6 s to stop, so within
// 1 s no state at v_E >= 11.25 m/s can complete the stop; an ego already stopped, in its lane's
// centre and touching the contender is in the zone. A tighter lane never enlarges the zone
// (the constraint only raises V_E; the scheme is monotone up to order_tolerance), and here it
// removes states; the zone lies inside the baseline.
TEST(ZoneSolves, EmergencyStopAgreesWithKinematicsAndItsLaneConstraint) {
  ZoneOptions o;
  o.baseline = true;
  const Scenario tight = small_stop(1.0, 0.8);
  const ZoneValues z = compute_zone(tight, o);
  const ZoneValues loose = compute_zone(small_stop(1.0, 100.0), {});
  const Grid<7> grid(tight.axes);
  std::size_t unstoppable = 0, removed = 0;
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const auto idx = grid.multi_index(f);
    const double x_R = grid.coordinate(0, idx[0]), y_E = grid.coordinate(1, idx[1]);
    const double y_C = grid.coordinate(2, idx[2]), psi_E = grid.coordinate(3, idx[3]);
    const double v_E = grid.coordinate(5, idx[5]);
    if (v_E >= 11) {
      ASSERT_GT(z.zone[f], 0) << f;
      ++unstoppable;
    }
    if (v_E == 0 && y_E == 0 && psi_E == 0 && std::hypot(x_R, y_C - y_E) <= 2.5) {
      EXPECT_LE(z.zone[f], 0) << f;
    }
    ASSERT_GE(z.zone[f], loose.zone[f] - order_tolerance(tight, f, loose.zone[f])) << f;
    removed += loose.zone[f] <= 0 && z.zone[f] > 0;
    // The baseline is solved on a grid of its own (the reduced coordinates, psi_E over the whole
    // circle) and lifted: the zone holds it up to the two solves' discretisation, compared near
    // its zero level, where the baseline is below 1 m (at 1-3 m the zone's lateral faces, which
    // the baseline's solve has not, lower the zone by up to 0.43 m).
    if (z.baseline[f] < 1) {
      ASSERT_GE(z.zone[f], z.baseline[f] - 0.05f) << f;
    }
  }
  EXPECT_EQ(unstoppable, std::size_t(grid.size()) * 2 / 5);
  EXPECT_GT(removed, 0u);
  EXPECT_GT(zone_fraction(z.zone), 0.0);
}

// The lane change's heading limit psi_max is held from the start, on the joint grid too: with
// psi_max = 0.25 rad on psi_E nodes 0.3 rad apart (ego_refinement 1: a node's cell is the node),
// every node at |psi_E| >= 0.3 breaks it and must hold V >= c = R_min (|psi_E| - psi_max) > 0;
// the limit only removes trajectories, so V never falls below the unlimited zone's (to the
// monotone scheme's order_tolerance); an ego already in the target lane and heading straight,
// touching the contender, is still in the zone. A limit beyond the psi_E axis is refused.
TEST(ZoneSolves, LaneChangeHeadingLimitHoldsOnTheWholePath) {
  auto small_lane_change = [](double heading_limit) {
    maneuvers::LaneChange lc;
    lc.heading_limit = heading_limit;
    return small_lane_frame(lc, 1.0);
  };
  const Scenario limited = small_lane_change(0.25);
  const ZoneValues z = compute_zone(limited, {});
  const ZoneValues free = compute_zone(small_lane_change(0), {});
  const double r_min = limited.ego.wheelbase / std::tan(limited.ego.steer_max);
  const Grid<7> grid(limited.axes);
  std::size_t broken = 0, removed = 0;
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const auto idx = grid.multi_index(f);
    const double x_R = grid.coordinate(0, idx[0]), y_E = grid.coordinate(1, idx[1]);
    const double y_C = grid.coordinate(2, idx[2]), psi_E = grid.coordinate(3, idx[3]);
    if (std::abs(psi_E) >= 0.3 - 1e-9) {
      ASSERT_GE(z.zone[f], float(r_min * (std::abs(psi_E) - 0.25))) << f;
      ++broken;
    }
    if (psi_E == 0 && y_E == 3.6 && y_C == 3.6 && x_R == 0) {
      EXPECT_LE(z.zone[f], 0) << f;
    }
    // The extrapolated ghost values' breach of the ordering reaches one node further in here
    // (up to 13 cm next to the y_C faces): 0.5 m within two nodes of a face.
    bool near_face = false;
    for (int k = 0; k < 4; ++k)
      near_face = near_face || idx[k] <= 1 || idx[k] >= limited.axes[k].points - 2;
    const double tolerance = near_face ? 0.5 : order_tolerance(limited, f, free.zone[f]);
    ASSERT_GE(z.zone[f], free.zone[f] - tolerance) << f;
    // Removed at psi_E = 0, where the limit holds: paths that would turn past it.
    removed += psi_E == 0 && free.zone[f] <= 0 && z.zone[f] > 0;
  }
  EXPECT_EQ(broken, std::size_t(grid.size()) * 4 / 5);
  EXPECT_GT(removed, 1000u);  // 2,190
  EXPECT_GT(zone_fraction(z.zone), 0.0);

  Scenario beyond = small_lane_change(0.7);
  try {
    beyond.validate();
    ADD_FAILURE() << "a heading limit beyond the psi_E axis was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("'heading_limit' = 0.7 rad must lie within the psi_E axis"),
        std::string::npos)
        << e.what();
  }
}

// The turn's rail end psi_end is held from the start, in both convolution methods: with
// psi_end = 1.8 rad on psi_E nodes 0.2 rad apart (ego_refinement 1), the nodes at psi_E = 2.0
// break it and must hold V >= p = R (psi_E - psi_end) = 4 m; the end only removes trajectories,
// so V never falls below the endless rail's (to order_tolerance); an ego past the target heading
// with the contender on top of it is still in the zone, and one whose collision needs more rail
// than is left is removed. An end beyond the psi_E axis, or short of the target, is refused.
TEST(ZoneSolves, TurnRailEndHoldsOnTheWholePath) {
  auto small_rail = [](double rail_end) {
    Scenario s = small_turn();
    std::get<maneuvers::Turn>(s.maneuver).rail_end = rail_end;
    return s;
  };
  const Scenario ended = small_rail(1.8);
  const double R = std::get<maneuvers::Turn>(ended.maneuver).rail_radius;
  const Grid<6> grid(ended.axes);
  const std::vector<double> past_target = {0, 0, 1.6, 0, 10, 5};
  for (const ConvolutionMethod m : {ConvolutionMethod::Fused, ConvolutionMethod::Sweep}) {
    const ZoneValues z = compute(ended, m, false);
    const ZoneValues free = compute(small_rail(0), m, false);
    std::size_t broken = 0, removed = 0;
    for (std::int64_t f = 0; f < grid.size(); ++f) {
      const auto idx = grid.multi_index(f);
      const double psi_E = grid.coordinate(2, idx[2]);
      if (psi_E > 1.9) {
        ASSERT_GE(z.zone[f], float(R * (psi_E - 1.8))) << f;
        ++broken;
      }
      ASSERT_GE(z.zone[f], free.zone[f] - order_tolerance(ended, f, free.zone[f])) << f;
      removed += free.zone[f] <= 0 && z.zone[f] > 0;
    }
    EXPECT_EQ(broken, std::size_t(grid.size()) / 8);
    EXPECT_GT(removed, 0u);
    EXPECT_LT(interpolate(ended.axes, z.zone, past_target), 0);
  }

  for (const auto& [end, message] :
       {std::pair{2.2, "'rail_end' = 2.2 rad must lie within the psi_E axis"},
        std::pair{1.2, "'rail_end' = 1.2 rad must reach |target_heading|"}}) {
    try {
      small_rail(end).validate();
      ADD_FAILURE() << "rail_end = " << end << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// A zone file reads back as written: the values bit for bit, the scenario from its stored text;
// a file whose attributes or axes contradict its scenario is refused, naming what differs.
TEST(ZoneFile, ReadsBackWhatWasWrittenAndRefusesALyingFile) {
  const Scenario s = parse_scenario(small_turn_file, "small.toml");
  ZoneOptions o;
  o.baseline = true;
  const ZoneValues z = compute_zone(s, o);
  const std::string path =
      (std::filesystem::temp_directory_path() / "hjzones_zone_file_test.h5").string();
  write_zone_file(path, s, "small.toml", o, z);
  const ZoneFile f = read_zone_file(path);
  EXPECT_EQ(f.zone, z.zone);
  EXPECT_EQ(f.baseline, z.baseline);
  EXPECT_EQ(maneuver_name(f.scenario.maneuver), "turn");
  EXPECT_EQ(f.scenario.text, s.text);
  EXPECT_EQ(f.header.attributes.at(zone_file::scenario_file_attribute), "small.toml");

  auto refusal = [&](auto edit) {
    ValueFileContents h = f.header;
    edit(h);
    write_value_file(path, h,
                     {{zone_file::value_dataset, std::span<const float>(f.zone)},
                      {zone_file::baseline_dataset, std::span<const float>(f.baseline)}});
    try {
      read_zone_file(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string m = refusal([](ValueFileContents& h) { h.attributes["maneuver"] = "lane_change"; });
  EXPECT_NE(m.find("attribute 'maneuver' is \"lane_change\""), std::string::npos) << m;
  m = refusal([](ValueFileContents& h) { h.axes[0].upper = 80; });
  EXPECT_NE(m.find("axes differ"), std::string::npos) << m;
  m = refusal([](ValueFileContents& h) { h.attributes.erase("scenario"); });
  EXPECT_NE(m.find("attribute 'scenario' is missing"), std::string::npos) << m;
  EXPECT_NE(m.find(path), std::string::npos) << m;
  std::filesystem::remove(path);
}

// A distributed computation's ranks each hold a block of the grid (GridBlock): the local margin
// and the face counts on blocks of axis 1 (the axis the turn's ranks split first), and on blocks
// of axes 1 and 0 (both cut, as a split into pencils does), put together, are those
// of the whole grid, node by node and face by face.
TEST(Zones, MarginsAndFaceCountsOnBlocksAddUpToTheWholeGrids) {
  const Scenario s = parse_scenario(std::string(small_turn_file) + R"([collision]
value_margin = 1.0
value_margin_per_clearance = 0.1
)",
                                    "local.toml");
  const std::vector<Axis>& a = s.axes;
  std::vector<float> whole(std::size_t(point_count(a)));
  for (std::size_t f = 0; f < whole.size(); ++f) whole[f] = float(3 * std::sin(0.37 * double(f)));
  std::vector<float> lowered = whole;
  lower_by_margin(s, lowered, s.zone_margin());
  const auto faces = boundary_contacts(a, whole, speed_axis_names(s));
  ASSERT_FALSE(faces.empty());
  const int n = a[1].points, cuts[] = {0, 1, n / 2, n};  // one block of a single plane
  std::vector<GridBlock> blocks;
  for (int b = 0; b + 1 < 4; ++b) blocks.push_back(GridBlock::planes(a, 1, cuts[b], cuts[b + 1]));
  const int split_by_axes = int(blocks.size());
  for (int b = 0; b + 1 < 4; ++b)
    for (int c : {0, 1}) {
      GridBlock both = GridBlock::planes(a, 1, cuts[b], cuts[b + 1]);
      both.begin[0] = c == 0 ? 0 : a[0].points / 2,
      both.end[0] = c == 0 ? a[0].points / 2 : a[0].points;
      blocks.push_back(both);
    }
  for (const bool two_axes : {false, true}) {
    std::map<std::pair<std::string, bool>, std::int64_t> summed;
    for (std::size_t i = two_axes ? split_by_axes : 0;
         i < (two_axes ? blocks.size() : split_by_axes); ++i) {
      const GridBlock& block = blocks[i];
      std::vector<float> mine = test_fixtures::block_of(whole, a, block);
      ASSERT_EQ(std::int64_t(mine.size()), block.points(a));
      for (const BoundaryContact& c : boundary_contacts(a, mine, speed_axis_names(s), {}, block))
        summed[{c.axis, c.upper}] += c.nodes;
      lower_by_margin(s, mine, s.zone_margin(), block);
      ASSERT_EQ(mine, test_fixtures::block_of(lowered, a, block));
    }
    ASSERT_EQ(summed.size(), faces.size());
    for (const BoundaryContact& c : faces)
      EXPECT_EQ((summed[{c.axis, c.upper}]), c.nodes)
          << c.axis << (two_axes ? " (2 axes cut)" : "");
  }
  EXPECT_THROW(lower_by_margin(s, lowered, s.zone_margin(), GridBlock::planes(a, 1, 0, 1)),
               std::invalid_argument);  // a dataset of another size
  EXPECT_THROW(boundary_contacts(a, whole, {}, {}, GridBlock::planes(a, 1, 2, 2)),
               std::invalid_argument);
}

TEST(Zones, BoundaryContactsNameTheAxis) {
  const std::vector<Axis> axes = {{"x_R", "m", -1, 1, 3, false}, {"v_C", "m/s", 0, 1, 3, false}};
  std::vector<float> v(9, 1.0f);
  v[0 * 3 + 0] = -1;  // x_R lower face and v_C lower face
  const auto c = boundary_contacts(axes, v, {"v_C"});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].axis, "x_R");
  EXPECT_FALSE(c[0].upper);
  EXPECT_EQ(c[0].nodes, 1);
  EXPECT_TRUE(boundary_contacts(axes, v, {"v_C"}, {{"x_R", false}}).empty());  // a closed face
}

// A difference of two axes (the reduced baseline's y_R = y_C - y_E) has its faces at the grid's
// corners where the two are at opposite ends, counted on blocks as on the whole grid.
TEST(Zones, BoundaryContactsOfADifferenceAreAtOppositeCorners) {
  const std::vector<Axis> axes = {{"y_E", "m", 0, 2, 3, false}, {"y_C", "m", -3, 3, 4, false}};
  const std::vector<GridFace> closed = {
      {"y_E", false}, {"y_E", true}, {"y_C", false}, {"y_C", true}};
  const std::vector<DifferenceAxis> y_R = {{"y_R", "y_C", "y_E"}};
  std::vector<float> v(12, 1.0f);  // v[i_E * 4 + i_C]
  v[0 * 4 + 3] = -1;               // y_C upper, y_E lower: y_R = 3 - 0, its upper end
  v[1 * 4 + 3] = -1;               // y_C upper, y_E in between: inside y_R's range
  v[2 * 4 + 3] = -2;               // y_C upper, y_E upper: inside
  v[2 * 4 + 0] = -1;               // y_C lower, y_E upper: y_R = -3 - 2, its lower end
  const auto c = boundary_contacts(axes, v, {}, closed, std::nullopt, y_R);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].axis, "y_R");
  EXPECT_FALSE(c[0].upper);
  EXPECT_EQ(c[0].nodes, 1);
  EXPECT_EQ(c[1].axis, "y_R");
  EXPECT_TRUE(c[1].upper);
  EXPECT_EQ(c[1].nodes, 1);
  std::int64_t upper = 0, lower = 0;
  for (const GridBlock& b : {GridBlock::planes(axes, 0, 0, 1), GridBlock::planes(axes, 0, 1, 3)})
    for (const BoundaryContact& x :
         boundary_contacts(axes, test_fixtures::block_of(v, axes, b), {}, closed, b, y_R))
      (x.upper ? upper : lower) += x.nodes;
  EXPECT_EQ(upper, 1);
  EXPECT_EQ(lower, 1);
  EXPECT_EQ(boundary_contacts(axes, v, {}).size(), 4u);  // without the closed faces: each axis'
}

// The reach tube of the centre distance to the scenario's zone collision radius over its horizon,
// on a grid whose first two axes are the vehicles' relative position, solved on `sys`.
template <class Sys>
std::vector<float> centre_distance_tube(const Scenario& s, const Grid<6>& grid, const Sys& sys) {
  std::vector<float> v(grid.size());
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const auto idx = grid.multi_index(f);
    v[f] = float(std::hypot(grid.coordinate(0, idx[0]), grid.coordinate(1, idx[1])) -
                 s.zone_collision_radius());
  }
  SolveProblem tube;
  tube.horizon = s.horizon;
  tube.mode = ReachMode::Tube;
  solve(grid, sys, s.solver, tube, std::span<float>(v));
  return v;
}

// The turn's baseline is the paper's maneuver-free one: the ego off its rail, on a grid whose
// psi_E axis covers the whole circle. A contender parked 5.7 m to the right of a left turn's start
// is reachable by a free ego at 10 m/s (it steers right) and by no ego on the rail, which turns
// away from it (the rail ego's distance to it stays at 4 m or more: V_rail >= 4 - r_col); and
// every rail path is a free one, so nowhere is the free value above the rail-only one, a tube of
// the same target solved here on the zone's grid with the rail's model. The psi_E nodes of the
// zone coincide with the baseline's (spacing 2 pi / 16), so the only difference is the model
// (and the smaller CFL step its steering allows), within which the zone, too, stays inside the
// free baseline (5 mm here).
TEST(ZoneSolves, TurnBaselineLetsTheEgoLeaveItsRail) {
  Scenario s = small_turn();
  const double h = 2 * pi / 16;
  s.axes[2] = {"psi_E", "rad", -h, 6 * h, 8, false};
  s.solver.dissipation = Dissipation::Godunov;
  const ZoneValues z = compute(s, ConvolutionMethod::Fused, true);

  const Grid<6> grid(s.axes);
  const auto& turn = std::get<maneuvers::Turn>(s.maneuver);
  const std::vector<float> rail = centre_distance_tube(
      s, grid, systems::RailJoint(s.ego, s.contender, turn.rail_radius, turn.turn_sign()));

  const std::vector<double> parked = {4, -4, 0, 0, 10, 0};
  EXPECT_LE(interpolate(s.axes, z.baseline, parked), 0);
  EXPECT_GE(interpolate(s.axes, rail, parked), 4 - s.collision_radius - 0.5);
  std::size_t lower = 0;
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    ASSERT_LE(z.baseline[f], rail[f] + 0.05f) << f;
    lower += z.baseline[f] < rail[f] - 0.5f;
  }
  EXPECT_GT(lower, std::size_t(grid.size()) / 20);
  for (std::size_t i = 0; i < z.zone.size(); ++i) ASSERT_GE(z.zone[i], z.baseline[i] - 0.05f) << i;
}

// The lane frame's free ego in the reduced coordinates (x_R, y_R = y_C - y_E, psi_E, psi_C, v_E,
// v_C), solved here as the engine should: the reach tube of the centre distance to the zone's
// collision radius, on FreeEgoJoint, y_R over the differences of the box's lateral bounds at the
// finer lateral spacing, psi_E on `psi_E`; returned at each zone node's reduced coordinates,
// interpolated multilinearly.
std::vector<float> reduced_lane_tube(const Scenario& s, const Axis& psi_E) {
  const Axis &x = s.axes[0], &y_E = s.axes[1], &y_C = s.axes[2];
  Axis y_R{"y_R", "m", y_C.lower - y_E.upper, y_C.upper - y_E.lower, 0, false};
  y_R.points =
      int(std::ceil((y_R.upper - y_R.lower) / std::min(y_E.spacing(), y_C.spacing()) - 1e-9)) + 1;
  const std::vector<Axis> reduced{x, y_R, psi_E, s.axes[4], s.axes[5], s.axes[6]};
  const std::vector<float> w =
      centre_distance_tube(s, Grid<6>(reduced), systems::FreeEgoJoint(s.ego, s.contender));
  const Grid<7> grid(s.axes);
  std::vector<float> out(grid.size());
  for (std::int64_t f = 0; f < grid.size(); ++f) {
    const auto idx = grid.multi_index(f);
    std::array<double, 7> c;
    for (int k = 0; k < 7; ++k) c[k] = grid.coordinate(k, idx[k]);
    const std::vector<double> at{c[0], c[2] - c[1], c[3], c[4], c[5], c[6]};
    // A tube is never above its target: capped by it where the interpolation crosses its kink.
    const double target = std::hypot(c[0], c[2] - c[1]) - s.zone_collision_radius();
    out[f] = float(std::min(interpolate(reduced, w, at), target));
  }
  return out;
}

// The lane frame's free baseline depends on y_E and y_C only through y_R = y_C - y_E (no rate
// depends on a lateral position, the collision is the centre distance, the baseline has no
// lane), and is solved on FreeEgoJoint's six coordinates with psi_E over the whole circle: the
// file's baseline is that tube, solved here, at every node (to float rounding: the two solves
// store their axes in different orders), so equal wherever y_C - y_E is; and nowhere above the
// target at its node.
TEST(ZoneSolves, LaneFrameBaselineIsTheReducedTubeAtEachNode) {
  Scenario s = small_lane_frame(maneuvers::LaneChange{}, 1.0);
  ASSERT_EQ(s.baseline_margin().uniform, 0);
  const ZoneValues z = compute(s, ConvolutionMethod::Fused, true);
  const Axis circle{"psi_E", "rad", -pi, pi, int(std::ceil(2 * pi / s.axes[3].spacing() - 1e-9)),
                    true};
  const std::vector<float> reduced = reduced_lane_tube(s, circle);
  const Grid<7> grid(s.axes);
  std::size_t capped = 0;
  for (std::size_t f = 0; f < reduced.size(); ++f) {
    ASSERT_NEAR(z.baseline[f], reduced[f], 1e-3) << f;
    const auto idx = grid.multi_index(std::int64_t(f));
    const double target = std::hypot(grid.coordinate(0, idx[0]),
                                     grid.coordinate(2, idx[2]) - grid.coordinate(1, idx[1])) -
                          s.zone_collision_radius();
    ASSERT_LE(z.baseline[f], target + 1e-5) << f;
    capped += z.baseline[f] >= target - 1e-5;
  }
  EXPECT_GT(capped, 0u);  // the target's minimum (y_R = 0) lies between two y_R nodes
}

// The lane frame's baselines (the lane change's, the emergency stop's) are the paper's
// maneuver-free one too: the ego's heading free of the box's psi_E range (which the zone's
// heading limit fills), on a grid whose psi_E axis covers the whole circle (here with the zone's
// psi_E nodes among its own). Every path of the ego within the psi_E range is a free one, so the
// free value is nowhere above that of the same reduced tube solved with psi_E on the box's range
// (its faces extrapolated) but for the discretisation (the free one's CFL step differs), and
// where the ego must turn further to reach the contender it is well below; the zone, its heading
// limited, lies inside the free baseline (compared where the zone is deeper than half a lateral
// spacing: the zone's solve has lateral faces, the baseline's has not, and their values differ
// by up to 0.2 m near the zero level).
TEST(ZoneSolves, LaneFrameBaselinesLetTheEgoTurnBeyondTheBox) {
  auto check = [&]<class M>(M maneuver) {
    SCOPED_TRACE(std::string(M::name));
    Scenario s = default_scenario(maneuver);
    for (Axis& a : s.axes)
      if (!a.periodic && a.name != "y_E" && a.name != "y_C") a.points = std::max(3, a.points / 2);
    const double h = 2 * pi / 12;
    s.axes[3] = {"psi_E", "rad", -h, h, 3, false};
    std::get<M>(s.maneuver).heading_limit = h;
    s.horizon = 2.0;
    s.ego_snapshots = 50;
    s.validate();
    const ZoneValues z = compute(s, ConvolutionMethod::Fused, true);
    const std::vector<float> boxed = reduced_lane_tube(s, s.axes[3]);
    const float half_spacing = float(s.axes[1].spacing() / 2);
    std::size_t lower = 0, inside_only_free = 0;
    for (std::size_t f = 0; f < boxed.size(); ++f) {
      if (std::abs(boxed[f]) < 2) {
        ASSERT_LE(z.baseline[f], boxed[f] + half_spacing) << f;
      }
      if (boxed[f] <= -half_spacing) {
        ASSERT_LE(z.baseline[f], 0) << f;  // the sets nest
      }
      lower += z.baseline[f] < boxed[f] - 1;
      inside_only_free += z.baseline[f] <= 0 && boxed[f] > 0;
    }
    EXPECT_GT(lower, boxed.size() / 20);
    EXPECT_GT(inside_only_free, boxed.size() / 50);
    for (std::size_t i = 0; i < z.zone.size(); ++i) {
      if (z.zone[i] <= -half_spacing) {
        ASSERT_LE(z.baseline[i], 0) << i;  // the zone inside the baseline
      }
    }
  };
  check(maneuvers::LaneChange{});
  check(maneuvers::EmergencyStop{});
}

// A maximum principle, on every maneuver with its shipped scheme (ENO2 + RK2, Godunov) on a coarse
// grid whose faces both zones touch: the baseline, a reach tube of G_col, stays within the range
// of G_col over the nodes, and the zone, whose targets max(V_E, G_col) are never below G_col,
// never falls below that range's minimum. With ghosts extrapolated away from zero or the stages
// unbounded, values fell far below it (to -40,814 m on the lane change demo's baseline).
TEST(ZoneSolves, ValuesStayWithinTheTargetsRangeOnEveryManeuver) {
  auto check = [&]<class M>(M maneuver) {
    Scenario s = default_scenario(maneuver);
    for (Axis& a : s.axes)
      if (!a.periodic) a.points = std::max(3, a.points / 3);
    s.ego_snapshots = 50;
    s.validate();
    const ZoneValues z = compute(s, ConvolutionMethod::Fused, true);
    const Grid<int(M::Joint::dimension)> grid(s.axes);
    auto axis = [&](std::string_view name) {
      for (std::size_t k = 0; k < s.axes.size(); ++k)
        if (s.axes[k].name == name) return int(k);
      return -1;
    };
    const int x = axis("x_R"), y_R = axis("y_R"), y_E = axis("y_E"), y_C = axis("y_C");
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (std::int64_t f = 0; f < grid.size(); ++f) {
      const auto idx = grid.multi_index(f);
      auto at = [&](int k) { return grid.coordinate(k, idx[k]); };
      const double dy = y_R >= 0 ? at(y_R) : at(y_C) - at(y_E);
      const float g = float(std::hypot(at(x), dy) - s.zone_collision_radius());
      lo = std::min(lo, g), hi = std::max(hi, g);
    }
    const float tol = 1e-4f * (1 + std::max(std::abs(lo), std::abs(hi)));
    for (std::int64_t f = 0; f < grid.size(); ++f) {
      ASSERT_GE(z.baseline[f], lo - tol) << M::name << " baseline " << f;
      ASSERT_LE(z.baseline[f], hi + tol) << M::name << " baseline " << f;
      ASSERT_GE(z.zone[f], lo - tol) << M::name << " zone " << f;
    }
    EXPECT_FALSE(boundary_contacts(s.axes, z.baseline, speed_axis_names(s)).empty()) << M::name;
    EXPECT_FALSE(boundary_contacts(s.axes, z.zone, speed_axis_names(s)).empty()) << M::name;
  };
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (check(std::variant_alternative_t<I, ManeuverSpec>{}), ...);
  }
  (std::make_index_sequence<std::variant_size_v<ManeuverSpec>>());
}

// A face is closed where the path constraint forbids the ego beyond it: both psi_E faces under
// a heading limit (at the bounds or inside them), the far psi_E face under a rail end; none
// without a path constraint.
TEST(Zones, ClosedFacesAreThoseThePathConstraintForbidsCrossing) {
  auto turn = [](double rail_end) {
    maneuvers::Turn t;
    t.rail_end = rail_end;
    return default_scenario(t);
  };
  EXPECT_TRUE(closed_faces(turn(0)).empty());
  EXPECT_EQ(closed_faces(turn(2.4)), (std::vector<GridFace>{{"psi_E", true}}));
  EXPECT_EQ(closed_faces(turn(2.0)), (std::vector<GridFace>{{"psi_E", true}}));
  maneuvers::LaneChange lc;
  EXPECT_TRUE(closed_faces(default_scenario(lc)).empty());
  lc.heading_limit = 0.5;
  EXPECT_EQ(closed_faces(default_scenario(lc)),
            (std::vector<GridFace>{{"psi_E", false}, {"psi_E", true}}));
  // Every maneuver's baseline is solved over every heading: its psi_E faces cut nothing off; the
  // lane frame's is solved on y_R = y_C - y_E: neither y_E's nor y_C's faces do.
  const std::vector<GridFace> psi_faces{{"psi_E", false}, {"psi_E", true}};
  EXPECT_EQ(baseline_closed_faces(turn(2.4)), psi_faces);
  EXPECT_TRUE(baseline_difference_axes(turn(2.4)).empty());
  const std::vector<GridFace> lane_faces{{"psi_E", false}, {"psi_E", true}, {"y_C", false},
                                         {"y_C", true},    {"y_E", false},  {"y_E", true}};
  const std::vector<DifferenceAxis> y_R{{"y_R", "y_C", "y_E"}};
  for (const Scenario& s : {default_scenario(lc), default_scenario(maneuvers::EmergencyStop{})}) {
    EXPECT_EQ(baseline_closed_faces(s), lane_faces);
    EXPECT_EQ(baseline_difference_axes(s), y_R);
  }
}

}  // namespace
}  // namespace hjzones

namespace hjzones {
namespace {

// A coarser and shorter turn than small_turn: the resume test solves it, with its free baseline,
// five times per method (the 1 s horizon still gives each phase several steps to stop in).
Scenario coarse_turn() {
  Scenario s = small_turn(1.0);
  s.sweep_collision_times = 3;
  s.axes = {{"x_R", "m", -24, 24, 9, false},      {"y_R", "m", -24, 24, 9, false},
            {"psi_E", "rad", 0.6, 2.0, 5, false}, {"psi_C", "rad", -pi, pi, 6, true},
            {"v_E", "m/s", 0, 10, 3, false},      {"v_C", "m/s", 0, 10, 3, false}};
  return s;
}

// Stopped after `stop_after` steps of phase `phase`, resumed from the checkpoint: the same
// zone and baseline, bit for bit, as the uninterrupted `full`.
void expect_resume_matches(const Scenario& s, const ZoneOptions& o, const ZoneValues& full,
                           const std::string& phase, int stop_after) {
  std::atomic<bool> stop{false};
  ZoneCheckpoint saved;
  ZoneOptions first = o;
  first.stop_requested = &stop;
  first.on_step = [&](const std::string& p, const StepInfo& st) {
    stop = p.rfind(phase, 0) == 0 && st.steps == stop_after;
  };
  first.on_checkpoint = [&](const ZoneCheckpoint& c) { saved = c; };
  ASSERT_EQ(compute_zone(s, first).summary.reason, StopReason::Interrupted) << phase;
  ASSERT_GT(saved.time, 0.0);

  ZoneOptions second = o;
  second.resume = &saved;
  const ZoneValues rest = compute_zone(s, second);
  ASSERT_EQ(rest.summary.reason, StopReason::ReachedHorizon);
  EXPECT_EQ(rest.zone, full.zone) << phase;
  EXPECT_EQ(rest.baseline, full.baseline) << phase;
}

// The turn's baseline has a grid of its own: stopped during it, the checkpoint is the finished
// zone (in the fused or the sweep's phase at the horizon) and the resume solves the baseline anew.
TEST(Zones, ResumedFromCheckpointMatchesUninterrupted) {
  const Scenario s = coarse_turn();
  for (const ConvolutionMethod m : {ConvolutionMethod::Fused, ConvolutionMethod::Sweep}) {
    ZoneOptions o;
    o.method = m;
    o.baseline = true;
    const ZoneValues full = compute_zone(s, o);
    ASSERT_GE(full.summary.zone.steps, 4);
    if (m == ConvolutionMethod::Fused)
      expect_resume_matches(s, o, full, "zone", 3);
    else
      expect_resume_matches(s, o, full, "zone 2/3", 2);
    expect_resume_matches(s, o, full, "baseline", 2);
  }
}

// joint_max_steps (benchmarks) stops the joint solve, not the ego solve, and the values it
// leaves are those of the full solve's first steps: the same as a full solve stopped there.
TEST(Zones, JointMaxStepsStopsOnlyTheJointSolve) {
  const Scenario s = small_turn();
  ZoneOptions o;
  o.joint_max_steps = 3;
  const ZoneValues z = compute_zone(s, o);
  EXPECT_EQ(z.summary.reason, StopReason::MaxSteps);
  EXPECT_EQ(z.summary.ego.reason, StopReason::ReachedHorizon);
  EXPECT_EQ(z.summary.zone.steps, 3);

  std::atomic<bool> stop{false};
  ZoneOptions interrupted;
  interrupted.stop_requested = &stop;
  interrupted.on_step = [&](const std::string& p, const StepInfo& st) {
    stop = p == "zone" && st.steps == 3;
  };
  const ZoneValues w = compute_zone(s, interrupted);
  ASSERT_EQ(w.summary.zone.steps, 3);
  EXPECT_EQ(z.zone, w.zone);
  o.joint_max_steps = -1;
  EXPECT_THROW(compute_zone(s, o), std::invalid_argument);
}

TEST(Zones, ResumeRejectsAForeignCheckpoint) {
  const Scenario s = small_turn();
  ZoneOptions o;
  ZoneCheckpoint c;
  c.phase = "sweep";
  o.resume = &c;
  EXPECT_THROW(compute_zone(s, o), std::invalid_argument);  // fused run, sweep checkpoint
  c.phase = "zone";
  EXPECT_THROW(compute_zone(s, o), std::invalid_argument);  // no grid
}

// The compute job's checks name the field and its constraint; every one of them, and the output
// path's, holds before anything is solved (no progress reported, nothing written).
TEST(ComputeJob, RefusesBadJobsBeforeTheFirstStep) {
  ComputeJob ok;
  ok.scenario = "s.toml", ok.out = "z.h5";
  EXPECT_NO_THROW(ok.validate());
  auto expect_refused = [&](ComputeJob job, const std::string& field, const std::string& why) {
    try {
      job.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  ComputeJob j = ok;
  j.scenario.clear();
  expect_refused(j, "ComputeJob.scenario", "empty");
  j = ok, j.out.clear();
  expect_refused(j, "ComputeJob.out", "empty");
  j = ok, j.threads = -1;
  expect_refused(j, "ComputeJob.threads", "[0, 1024]");
  j = ok, j.collision_times = 0;
  expect_refused(j, "ComputeJob.collision_times", "[1, 10000]");
  j = ok, j.step_limit = std::numeric_limits<double>::quiet_NaN();
  expect_refused(j, "ComputeJob.step_limit", ">= 1");
  j = ok, j.checkpoint_every = -1;
  expect_refused(j, "ComputeJob.checkpoint_every", ">= 0");

  // A job writing onto its own scenario stops before the first step, the scenario untouched.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "hjzones_job_test";
  std::filesystem::create_directories(dir);
  const std::string scenario = (dir / "tiny.toml").string();
  std::filesystem::copy_file(std::string(HJZONES_TEST_DATA_DIR) + "/tiny_turn.toml", scenario,
                             std::filesystem::copy_options::overwrite_existing);
  const auto size = std::filesystem::file_size(scenario);
  ComputeJob self;
  self.scenario = self.out = scenario;
  int steps = 0;
  ComputeJobEvents events;
  events.on_step = [&](const std::string&, const StepInfo&) { ++steps; };
  try {
    run_compute_job(self, events);
    ADD_FAILURE() << "the scenario was overwritten";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("is the input file"), std::string::npos) << e.what();
  }
  EXPECT_EQ(steps, 0);
  EXPECT_EQ(std::filesystem::file_size(scenario), size);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hjzones
