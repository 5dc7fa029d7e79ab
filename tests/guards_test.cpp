// The guards that stop a computation before it starts or as soon as it goes wrong: the step
// estimate against the real step count, the step limit, the memory estimate against the
// machine, non-finite values, thread counts.
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/resources.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/systems/single_integrator.hpp"
#include "hjzones/zones.hpp"

namespace hjzones {
namespace {

constexpr double pi = std::numbers::pi;

Grid<2> square(int n, double half) {
  return Grid<2>(std::array<Axis, 2>{Axis{"x", "m", -half, half, n, false},
                                     Axis{"y", "m", -half, half, n, false}});
}

std::vector<float> disc(const Grid<2>& g) {
  std::vector<float> v(g.size());
  for (std::int64_t f = 0; f < g.size(); ++f) {
    const auto i = g.multi_index(f);
    v[f] = float(std::hypot(g.coordinate(0, i[0]), g.coordinate(1, i[1])) - 0.5);
  }
  return v;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

// The estimate counts the solver's own loop: the same number of steps, with snapshots.
TEST(Guards, StepEstimateEqualsTheStepsTaken) {
  const Grid<2> g = square(41, 2.0);
  const systems::SingleIntegrator sys{1.0};
  for (const std::vector<double>& snaps : {std::vector<double>{}, {0.1, 0.25, 0.3}, {0.05, 0.5}}) {
    SolveProblem o;
    o.horizon = 0.5;
    o.snapshot_times = snaps;
    std::vector<float> v = disc(g);
    const StepEstimate e = estimate_steps(g, sys, SchemeOptions{}, o);
    const SolveSummary s = solve(g, sys, SchemeOptions{}, o, std::span<float>(v));
    EXPECT_EQ(e.steps, s.steps) << snaps.size() << " snapshots";
    EXPECT_DOUBLE_EQ(e.dt, s.dt);
  }
}

// A horizon of 1e300 s or a CFL of 1e-300 is refused before the first step, with the figures.
TEST(Guards, StepLimitRefusesRunawaySolves) {
  const Grid<2> g = square(21, 2.0);
  const systems::SingleIntegrator sys{1.0};
  std::vector<float> v = disc(g);
  const std::vector<float> before = v;
  SchemeOptions o;
  SolveProblem p;
  p.horizon = 1e300;
  std::string m = message_of([&] { solve(g, sys, o, p, std::span<float>(v)); });
  EXPECT_NE(m.find("step_limit = 100000"), std::string::npos) << m;
  EXPECT_NE(m.find("1e+300"), std::string::npos) << m;
  p.horizon = 1;
  o.cfl = 1e-300;
  m = message_of([&] { solve(g, sys, o, p, std::span<float>(v)); });
  EXPECT_NE(m.find("step_limit"), std::string::npos) << m;
  EXPECT_EQ(v, before);  // refused before touching the values
  // Asked for explicitly, a long solve runs: 20 steps at CFL 0.1 (dt = 0.01 s) over 0.2 s.
  p.horizon = 0.2;
  o.cfl = 0.1;
  o.step_limit = 10;
  EXPECT_THROW(solve(g, sys, o, p, std::span<float>(v)), std::invalid_argument);
  o.step_limit = 20;
  EXPECT_EQ(solve(g, sys, o, p, std::span<float>(v)).steps, 20);
}

TEST(Guards, NonFiniteValuesAreAnErrorNamingTheStep) {
  const Grid<2> g = square(21, 2.0);
  std::vector<float> v = disc(g);
  v[5] = std::numeric_limits<float>::quiet_NaN();
  SolveProblem o;
  o.horizon = 0.5;
  std::string m = message_of(
      [&] { solve(g, systems::SingleIntegrator{1.0}, SchemeOptions{}, o, std::span<float>(v)); });
  EXPECT_NE(m.find("1 non-finite"), std::string::npos) << m;
  // Finite input whose first step overflows.
  v = disc(g);
  for (float& x : v) x *= 1.4e38f;  // finite (below 3.3e38), but its first step overflows
  m = message_of(
      [&] { solve(g, systems::SingleIntegrator{1.0}, SchemeOptions{}, o, std::span<float>(v)); });
  EXPECT_NE(m.find("non-finite (NaN or infinity) at step 1"), std::string::npos) << m;
}

TEST(Guards, ThreadCountsAreBounded) {
  SchemeOptions o;
  o.threads = max_threads;
  EXPECT_NO_THROW(o.validate());
  o.threads = max_threads + 1;
  EXPECT_NE(message_of([&] { o.validate(); }).find("threads = 1025 must be in [0, 1024]"),
            std::string::npos);
  o.threads = -1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

Scenario small_turn() {
  Scenario s;
  s.maneuver = maneuvers::Turn{};
  s.horizon = 1.0;
  s.ego.speed_max = s.contender.speed_max = 10;
  s.axes = {{"x_R", "m", -24, 24, 13, false},     {"y_R", "m", -24, 24, 13, false},
            {"psi_E", "rad", 0.6, 2.0, 8, false}, {"psi_C", "rad", -pi, pi, 8, true},
            {"v_E", "m/s", 0, 10, 5, false},      {"v_C", "m/s", 0, 10, 5, false}};
  s.solver.scheme = SpatialScheme::Upwind1;
  s.solver.rk_order = 1;
  s.ego_snapshots = 20;
  return s;
}

// The plan's step counts are the steps each phase takes, fused and swept.
TEST(Guards, ZonePlanStepsEqualTheStepsTaken) {
  Scenario s = small_turn();
  s.sweep_collision_times = 3;
  for (const int k : {0, 1}) s.axes[std::size_t(k)].points = 9;
  s.axes[2].points = 5, s.axes[3].points = 6, s.axes[4].points = 3, s.axes[5].points = 3;
  for (ConvolutionMethod m : {ConvolutionMethod::Fused, ConvolutionMethod::Sweep}) {
    ZoneOptions o;
    o.method = m;
    o.baseline = true;
    const ZonePlan p = plan_zone(s, o);
    const ZoneValues z = compute_zone(s, o);
    EXPECT_EQ(p.ego_steps, z.summary.ego.steps);
    EXPECT_EQ(p.zone_steps, z.summary.zone.steps);
    EXPECT_EQ(p.baseline_steps, z.summary.baseline.steps);
    EXPECT_DOUBLE_EQ(p.joint_dt, z.summary.zone.dt);
    EXPECT_EQ(p.joint_points, 9 * 9 * 5 * 6 * 3 * 3);
    // zone + baseline + the reordering copy, at least; the estimate is an upper bound.
    EXPECT_GE(p.peak_bytes, 3.0 * 4 * p.joint_points);
  }
}

// A horizon of 1e300 s, a contender at 1e9 m/s, a steering limit a hair under pi/2 and a CFL
// of 1e-300 would each run (nearly) forever: refused with the step count, before allocating.
TEST(Guards, RunawayZonesAreRefusedUpFront) {
  auto refusal = [](const Scenario& s) { return message_of([&] { compute_zone(s); }); };
  Scenario s = small_turn();
  s.horizon = 1e300;
  EXPECT_NE(refusal(s).find("step_limit"), std::string::npos) << refusal(s);
  s = small_turn();
  s.contender.speed_max = 1e9;
  s.axes[5].upper = 1e9;
  EXPECT_NE(refusal(s).find("step_limit"), std::string::npos) << refusal(s);
  s = small_turn();
  s.contender.steer_max = std::nextafter(pi / 2, 0.0);
  EXPECT_NE(refusal(s).find("step_limit"), std::string::npos) << refusal(s);
  s = small_turn();
  s.solver.cfl = 1e-300;
  EXPECT_NE(refusal(s).find("step_limit"), std::string::npos) << refusal(s);
}

// 1000 points on six axes (1e18 points) or 2^31 - 1 on one: refused at once with the figure.
TEST(Guards, GridsThatCannotFitAreRefusedBeforeAllocating) {
  Scenario s = small_turn();
  for (int k = 0; k < 6; ++k) s.axes[k].points = 1000;
  std::string m = message_of([&] { compute_zone(s); });
  EXPECT_NE(m.find("GiB of memory, more than this machine's"), std::string::npos) << m;
  s = small_turn();
  s.axes[0].points = std::numeric_limits<int>::max();
  m = message_of([&] { plan_zone(s, {}); });
  EXPECT_NE(m.find("GiB of memory"), std::string::npos) << m;
  EXPECT_THROW(check_fits_in_memory(std::nan(""), "x"), std::invalid_argument);
  EXPECT_NO_THROW(check_fits_in_memory(1e6, "x"));
  EXPECT_GT(physical_memory_bytes(), 1 << 28);
  EXPECT_LE(available_memory_bytes(), physical_memory_bytes());
}

// Ranks that share a machine: each fitting its memory alone is not enough, their plans together
// must (the figures plan_zone sums over them under MPI; tests/mpi_zones_test.cpp).
TEST(Guards, RanksThatShareAMachineMustFitItsMemoryTogether) {
  const Scenario s = small_turn();
  const double physical = double(physical_memory_bytes());
  ZonePlan p;
  p.joint_points = 1000;
  p.ranks = 4;
  p.peak_bytes = 0.4 * physical;  // each rank alone fits
  p.machine_ranks = 4;
  p.machine_peak_bytes = 4 * 0.4 * physical;
  const std::string m = message_of([&] { check_zone_plan(p, s, {}); });
  EXPECT_NE(m.find("on the 4 ranks that share this machine together, more than its"),
            std::string::npos)
      << m;
  EXPECT_TRUE(p.exceeds_available_memory());
  p.machine_ranks = 2;  // two machines of two ranks
  p.machine_peak_bytes = 2 * 0.4 * physical;
  EXPECT_NO_THROW(check_zone_plan(p, s, {}));
  p.machine_ranks = 1;  // one rank per machine: its own figure, the machine sum unused
  p.machine_peak_bytes = 0;
  EXPECT_NO_THROW(check_zone_plan(p, s, {}));
  EXPECT_NE(p.report().find("per rank of 4"), std::string::npos) << p.report();
  EXPECT_EQ(p.report().find("on this machine"), std::string::npos) << p.report();
}

}  // namespace
}  // namespace hjzones
