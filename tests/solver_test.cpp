// The solver against analytic solutions, the plain reference loop, and its own invariants.
#include <atomic>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "grid_samples.hpp"

#include "hjzones/permuted_system.hpp"
#include "hjzones/reference_solver.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/systems/advection.hpp"
#include "hjzones/systems/air3d.hpp"
#include "hjzones/systems/dubins_car.hpp"
#include "hjzones/systems/rail.hpp"
#include "hjzones/systems/single_integrator.hpp"

namespace hjzones {
namespace {

constexpr double pi = std::numbers::pi;

using test_fixtures::sample;

Grid<2> square(int n, double half) {
  return Grid<2>(std::array<Axis, 2>{Axis{"x", "m", -half, half, n, false},
                                     Axis{"y", "m", -half, half, n, false}});
}
Grid<3> air3d_grid(int n) {
  return Grid<3>(std::array<Axis, 3>{Axis{"x", "m", -6, 20, n, false},
                                     Axis{"y", "m", -10, 10, n, false},
                                     Axis{"psi", "rad", 0, 2 * pi, n, true}});
}

// Tube of a disc under x' = u, |u| <= v: the signed distance shrinks by v s.
double single_integrator_error(int n, SpatialScheme s, int rk) {
  const Grid<2> grid = square(n, 2.0);
  auto v = sample<double>(grid, [](auto x) { return std::hypot(x[0], x[1]) - 0.5; });
  SchemeOptions opt;
  SolveProblem problem;
  opt.scheme = s;
  opt.rk_order = rk;
  problem.mode = ReachMode::Tube;
  problem.horizon = 0.8;
  const SolveSummary sum =
      solve(grid, systems::SingleIntegrator{1.0}, opt, problem, std::span<double>(v));
  EXPECT_EQ(sum.reason, StopReason::ReachedHorizon);
  EXPECT_DOUBLE_EQ(sum.final_time, 0.8);
  const auto exact = sample<double>(grid, [](auto x) { return std::hypot(x[0], x[1]) - 1.3; });
  double err = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::abs(exact[i]) < 0.4) err = std::max(err, std::abs(v[i] - exact[i]));
  return err;
}

TEST(Solver, SingleIntegratorTubeMatchesAnalyticDistance) {
  const double h = 4.0 / 80;
  const double coarse = single_integrator_error(81, SpatialScheme::ENO2, 2);
  const double fine = single_integrator_error(161, SpatialScheme::ENO2, 2);
  EXPECT_LT(coarse, h);
  EXPECT_LT(fine, coarse * 0.6);  // converges under refinement
  EXPECT_LT(single_integrator_error(81, SpatialScheme::WENO5, 3), coarse);
  EXPECT_LT(single_integrator_error(81, SpatialScheme::Upwind1, 1), 2 * h);
}

// Tube <= set: exact for a monotone scheme (upwind + RK1 at CFL <= 1: the tube step is
// min(u, S u) and S is monotone), and within a tenth of the spacing for ENO2 + RK2 (the worst
// case is at the grid boundary, far from the zero level set).
TEST(Solver, DubinsTubeBelowSetAndMonotoneInTime) {
  const Grid<3> grid(std::array<Axis, 3>{Axis{"x", "m", -3, 3, 31, false},
                                         Axis{"y", "m", -3, 3, 31, false},
                                         Axis{"theta", "rad", -pi, pi, 24, true}});
  const auto l = sample<float>(grid, [](auto x) { return std::hypot(x[0], x[1]) - 1.0; });
  for (const auto scheme : {SpatialScheme::Upwind1, SpatialScheme::ENO2}) {
    SchemeOptions opt;
    SolveProblem problem;
    opt.scheme = scheme;
    opt.rk_order = scheme == SpatialScheme::Upwind1 ? 1 : 2;
    problem.horizon = 1.5;
    problem.snapshot_times = {0.5, 1.0, 1.5};
    auto set = l, tube = l;
    solve(grid, systems::DubinsCar{}, opt, problem, std::span<float>(set));
    problem.mode = ReachMode::Tube;
    std::vector<std::vector<float>> snaps;
    SolveHooks<float> hooks;
    hooks.on_snapshot = [&](double, std::span<const float> v) {
      snaps.emplace_back(v.begin(), v.end());
    };
    solve(grid, systems::DubinsCar{}, opt, problem, std::span<float>(tube), hooks);
    ASSERT_EQ(snaps.size(), 3u);
    const float tol = scheme == SpatialScheme::Upwind1 ? 1e-5f : float(0.1 * grid.spacing(0));
    std::size_t strictly_below = 0;
    for (std::size_t i = 0; i < l.size(); ++i) {
      ASSERT_LE(tube[i], set[i] + tol) << to_string(scheme) << " " << i;
      ASSERT_LE(tube[i], l[i]) << i;  // a tube only ever grows
      ASSERT_LE(snaps[1][i], snaps[0][i]) << i;
      ASSERT_LE(snaps[2][i], snaps[1][i]) << i;
      strictly_below += tube[i] < set[i] - 0.1f;
    }
    // The set really differs: states that pass through the target and leave it by s = 1.5.
    EXPECT_GT(strictly_below, 1000u);
  }
}

// The fused time-varying target against a brute-force sweep of separate solves, one per step.
TEST(Solver, TimeVaryingTargetMatchesSweepOfSeparateSolves) {
  const Grid<2> grid = square(31, 2.0);
  auto g = [&](double s) {  // a disc moving right at speed 0.6
    return sample<double>(grid,
                          [s](auto x) { return std::hypot(x[0] + 0.8 - 0.6 * s, x[1]) - 0.4; });
  };
  const systems::SingleIntegrator sys{0.5};
  for (const auto scheme : {SpatialScheme::Upwind1, SpatialScheme::ENO2}) {
    SchemeOptions opt;
    SolveProblem problem;
    opt.scheme = scheme;
    opt.rk_order = scheme == SpatialScheme::Upwind1 ? 1 : 2;
    problem.horizon = 1.0;
    auto probe = g(0);
    const double dt = solve(grid, sys, opt, problem, std::span<double>(probe)).dt;
    const int steps = 12;
    problem.horizon = steps * dt;

    auto fused = g(0);
    SolveHooks<double> hooks;
    std::vector<double> gs;
    hooks.target_at = [&](double s) { gs = g(s); };
    hooks.target_line = [&](std::span<const int> idx, std::span<double> line) {
      ASSERT_EQ(idx.size(), 1u);
      for (std::size_t i = 0; i < line.size(); ++i) line[i] = gs[idx[0] * line.size() + i];
    };
    const SolveSummary fs = solve(grid, sys, opt, problem, std::span<double>(fused), hooks);
    ASSERT_EQ(fs.steps, steps);

    std::vector<double> sweep = g(problem.horizon);
    for (int k = 0; k < steps; ++k) {
      auto v = g(k * dt);
      SolveProblem o = problem;
      o.horizon = (steps - k) * dt;
      solve(grid, sys, opt, o, std::span<double>(v));
      for (std::size_t i = 0; i < v.size(); ++i) sweep[i] = std::min(sweep[i], v[i]);
    }
    double diff = 0;
    for (std::size_t i = 0; i < sweep.size(); ++i) {
      diff = std::max(diff, std::abs(fused[i] - sweep[i]));
      // A monotone scheme gives S(min(a, b)) <= min(S a, S b): fused never less complete.
      if (scheme == SpatialScheme::Upwind1) {
        ASSERT_LE(fused[i], sweep[i] + 1e-12) << i;
      }
    }
    EXPECT_LT(diff, grid.spacing(0)) << to_string(scheme);
  }
}

// Solves one step at a time (max_steps = 1, resumed from start_time), calling after(s) with the
// time-to-go reached after each step; returns the number of steps.
template <class Sys>
int solve_step_by_step(const Grid<2>& grid, const Sys& sys, const SchemeOptions& opt,
                       SolveProblem problem, std::vector<double>& v,
                       const std::function<void(double)>& after) {
  problem.max_steps = 1;
  int steps = 0;
  for (const double horizon = problem.horizon; problem.start_time < horizon; ++steps) {
    problem.start_time = solve(grid, sys, opt, problem, std::span<double>(v)).final_time;
    after(problem.start_time);
  }
  return steps;
}

// The target imposed inside the last Runge-Kutta stage against a plain loop: one step at a
// time (max_steps = 1, resumed from start_time), then V <- min(V, g(., s)) over the array.
TEST(Solver, TargetInLastStageEqualsASeparatePassAfterEachStep) {
  const Grid<2> grid = square(25, 2.0);
  auto g = [&](double s) {
    return sample<double>(grid, [s](auto x) { return std::hypot(x[0] - 0.5 * s, x[1]) - 0.5; });
  };
  const systems::SingleIntegrator sys{0.7};
  for (const int rk : {1, 2, 3}) {
    SchemeOptions opt;
    SolveProblem problem;
    // Forward Euler only with upwind1 (validate() refuses it with the higher-order schemes).
    opt.scheme = rk == 1 ? SpatialScheme::Upwind1 : SpatialScheme::WENO5;
    opt.rk_order = rk;
    problem.horizon = 0.6;
    auto fused = g(0);
    SolveHooks<double> hooks;
    std::vector<double> gs;
    hooks.target_at = [&](double s) { gs = g(s); };
    hooks.target_line = [&](std::span<const int> idx, std::span<double> line) {
      std::copy_n(gs.begin() + idx[0] * line.size(), line.size(), line.begin());
    };
    const SolveSummary fs = solve(grid, sys, opt, problem, std::span<double>(fused), hooks);

    auto plain = g(0);
    const int steps = solve_step_by_step(grid, sys, opt, problem, plain, [&](double s) {
      const auto gt = g(s);
      for (std::size_t i = 0; i < plain.size(); ++i) plain[i] = std::min(plain[i], gt[i]);
    });
    ASSERT_EQ(steps, fs.steps) << "rk " << rk;
    for (std::size_t i = 0; i < plain.size(); ++i) ASSERT_EQ(fused[i], plain[i]) << rk << " " << i;
  }
}

// The state constraint imposed inside the last stage against a plain loop, as for the target:
// one step at a time, then V <- max(min(V, l), c) over the array.
TEST(Solver, ConstraintInLastStageEqualsASeparatePassAfterEachStep) {
  const Grid<2> grid = square(25, 2.0);
  const auto l = sample<double>(grid, [](auto x) { return std::hypot(x[0] - 1, x[1]) - 0.3; });
  const auto c = sample<double>(grid, [](auto x) { return 0.2 - std::abs(x[0]); });
  auto line_of = [&](const std::vector<double>& a) {
    return [&a](std::span<const int> idx, std::span<double> line) {
      std::copy_n(a.begin() + idx[0] * line.size(), line.size(), line.begin());
    };
  };
  const systems::SingleIntegrator sys{0.7};
  for (const int rk : {1, 2, 3}) {
    SchemeOptions opt;
    SolveProblem problem;
    // Forward Euler only with upwind1 (validate() refuses it with the higher-order schemes).
    opt.scheme = rk == 1 ? SpatialScheme::Upwind1 : SpatialScheme::ENO2;
    opt.rk_order = rk;
    problem.horizon = 0.6;
    std::vector<double> fused(l.size());
    for (std::size_t i = 0; i < l.size(); ++i) fused[i] = std::max(l[i], c[i]);
    auto plain = fused;
    SolveHooks<double> hooks;
    hooks.target_line = line_of(l);
    hooks.constraint_line = line_of(c);
    const SolveSummary fs = solve(grid, sys, opt, problem, std::span<double>(fused), hooks);

    const int steps = solve_step_by_step(grid, sys, opt, problem, plain, [&](double) {
      for (std::size_t i = 0; i < plain.size(); ++i)
        plain[i] = std::max(std::min(plain[i], l[i]), c[i]);
    });
    ASSERT_EQ(steps, fs.steps) << "rk " << rk;
    for (std::size_t i = 0; i < plain.size(); ++i) ASSERT_EQ(fused[i], plain[i]) << rk << " " << i;
  }
}

// Reach-avoid against its geometric truth: a wall between a state and the target makes the
// shortest admissible path go around it. From (-1, 0) to the disc of radius 0.2 at (1, 0) the
// straight path is 1.8 long, the path around the wall |x| <= 0.1, |y| <= 0.8 is
// 2 hypot(0.9, 0.8) - 0.2 = 2.208 long; at speed 1 and horizon 2 the state reaches the target
// without the wall and cannot with it. States whose straight path misses the wall are unaffected.
TEST(Solver, ConstraintMakesTheReachSetGoAroundAWall) {
  const Grid<2> grid = square(81, 2.0);
  const auto l = sample<float>(grid, [](auto x) { return std::hypot(x[0] - 1, x[1]) - 0.2; });
  const auto c = sample<float>(grid, [](auto x) {  // > 0 inside the wall
    return std::min(0.1 - std::abs(x[0]), 0.8 - std::abs(x[1]));
  });
  const systems::SingleIntegrator sys{1.0};
  SchemeOptions opt;
  SolveProblem problem;
  problem.horizon = 2.0;
  problem.mode = ReachMode::Tube;
  auto free = l;
  solve(grid, sys, opt, problem, std::span<float>(free));
  std::vector<float> walled(l.size());
  for (std::size_t i = 0; i < l.size(); ++i) walled[i] = std::max(l[i], c[i]);
  SolveHooks<float> hooks;
  hooks.constraint_line = [&](std::span<const int> idx, std::span<float> line) {
    std::copy_n(c.begin() + idx[0] * line.size(), line.size(), line.begin());
  };
  solve(grid, sys, opt, problem, std::span<float>(walled), hooks);
  auto at = [&](const std::vector<float>& v, double x, double y) {
    return v[grid.flat_index({int(std::lround((x + 2) / 0.05)), int(std::lround((y + 2) / 0.05))})];
  };
  EXPECT_LT(at(free, -1, 0), -0.1);                     // exact: 1.8 - 2 = -0.2
  EXPECT_GT(at(walled, -1, 0), 0.05);                   // exact: 2.208 - 2 = +0.208
  EXPECT_GT(at(walled, 0, 0), 0);                       // inside the wall
  EXPECT_NEAR(at(walled, 1, 1), at(free, 1, 1), 1e-6);  // straight path clear of the wall
  // A tube's value is min_t l(x(t)) >= min l = -0.2, reached within the horizon there.
  EXPECT_NEAR(at(free, 1, 1), -0.2, 0.02);
}

TEST(Solver, PeriodicAxisWrapsIndependentlyOfItsOrigin) {
  // The same nodes, theta = j * 2 pi / 32, once as [-pi, pi) and once as [0, 2 pi): the wrap
  // joins different nodes in each, so any wrap error shows as a mismatch.
  auto run = [](double lo) {
    const Grid<3> grid(std::array<Axis, 3>{Axis{"x", "m", -3, 3, 21, false},
                                           Axis{"y", "m", -3, 3, 21, false},
                                           Axis{"theta", "rad", lo, lo + 2 * pi, 32, true}});
    auto v = sample<double>(
        grid, [](auto x) { return std::hypot(x[0] - 1, x[1]) - 0.8 + 0.3 * std::cos(x[2]); });
    SchemeOptions opt;
    SolveProblem problem;
    opt.scheme = SpatialScheme::WENO5;
    opt.rk_order = 3;
    problem.horizon = 0.7;
    solve(grid, systems::DubinsCar{}, opt, problem, std::span<double>(v));
    return v;
  };
  const auto a = run(-pi), b = run(0.0);
  for (int i = 0; i < 21 * 21; ++i)
    for (int j = 0; j < 32; ++j)
      ASSERT_NEAR(a[i * 32 + j], b[i * 32 + (j + 16) % 32], 1e-9) << i << " " << j;
}

TEST(Solver, ResultsIdenticalForAnyThreadCount) {
  const Grid<3> grid = air3d_grid(21);
  const systems::Air3D sys;
  const auto l = sample<float>(grid, [&](auto x) { return sys.target(x[0], x[1]); });
  for (const auto d : {Dissipation::GlobalLF, Dissipation::LocalLF}) {
    SchemeOptions opt;
    SolveProblem problem;
    opt.dissipation = d;
    problem.horizon = 0.5;
    auto one = l, two = l;
    opt.threads = 1;
    solve(grid, sys, opt, problem, std::span<float>(one));
    opt.threads = 2;
    solve(grid, sys, opt, problem, std::span<float>(two));
    ASSERT_EQ(one, two);
  }
}

// One Euler step of the fast kernel against the plain reference loop, for every combination.
template <class Sys, int N>
void expect_matches_reference(const Grid<N>& grid, const Sys& sys, const std::vector<double>& u0) {
  const AxisTables<double, N> tab(grid);
  std::vector<Dissipation> fluxes{Dissipation::GlobalLF, Dissipation::LocalLF};
  if constexpr (SeparableSystem<Sys, double>) fluxes.push_back(Dissipation::Godunov);
  for (const SpatialScheme scheme : Schemes::ids)
    for (auto diss : fluxes)
      for (auto boundary : {Boundary::Extrapolate, Boundary::Constant})
        for (bool bounded : {false, true})
          for (auto mode : {ReachMode::Set, ReachMode::Tube}) {
            SchemeOptions opt;
            SolveProblem problem;
            opt.scheme = scheme;
            opt.dissipation = diss;
            opt.boundary = boundary;
            opt.bounded = bounded;
            problem.mode = mode;
            opt.rk_order = 1;
            const auto [rate, alpha] = dissipation_bounds(grid, sys, tab, diss, 1);
            problem.horizon = 0.9 * opt.cfl / rate;  // exactly one (shortened) step
            auto fast = u0;
            // One Euler stage of every scheme: through the dispatch, since validate() refuses
            // forward Euler for a whole solve with the higher-order schemes.
            ASSERT_EQ(detail::dispatch_solve(grid, sys, opt, problem, std::span<double>(fast),
                                             SolveHooks<double>{}, nullptr)
                          .steps,
                      1);
            const auto ref = reference::euler_stage<Sys, double, N>(
                grid, sys, scheme, diss, boundary, mode, alpha, u0, problem.horizon, bounded);
            for (std::size_t i = 0; i < ref.size(); ++i)
              ASSERT_NEAR(fast[i], ref[i], 1e-12 * (1 + std::abs(ref[i])))
                  << to_string(scheme) << " " << to_string(diss) << " " << to_string(boundary)
                  << " " << (bounded ? "bounded " : "") << to_string(mode) << " " << i;
          }
}

TEST(Solver, FastKernelMatchesPlainReferenceLoop) {
  const Grid<3> grid = air3d_grid(9);  // small: every node is near a boundary or the wrap
  const systems::Air3D sys;
  expect_matches_reference(grid, sys, sample<double>(grid, [&](auto x) {
                             return sys.target(x[0], x[1]) + std::sin(3 * x[2]) * 0.5;
                           }));
  const Grid<4> g4(
      std::array<Axis, 4>{Axis{"a", "m", -1, 1, 5, false}, Axis{"b", "m", -1, 1, 4, true},
                          Axis{"c", "m", -1, 1, 6, false}, Axis{"d", "m", -1, 1, 7, false}});
  systems::Advection<4> adv{{0.3, -1.0, 0.7, -0.2}};
  expect_matches_reference(g4, adv, sample<double>(g4, [](auto x) {
                             return std::cos(2 * x[0]) - x[1] * x[2] + std::sin(3 * x[3]);
                           }));
  // A zone's joint system, stored permuted: saturated speed faces, the rail's drift, a periodic
  // heading, and the Godunov flux on every kind of axis.
  const Grid<6> g6(std::array<Axis, 6>{
      Axis{"y_R", "m", -8, 8, 5, false}, Axis{"psi_E", "rad", -0.4, 2.0, 4, false},
      Axis{"psi_C", "rad", -pi, pi, 5, true}, Axis{"v_E", "m/s", 0, 10, 3, false},
      Axis{"v_C", "m/s", 0, 10, 4, false}, Axis{"x_R", "m", -10, 10, 7, false}});
  const systems::VehicleLimits lim{.speed_max = 10};
  const PermutedSystem<systems::RailJoint, systems::RailJoint::storage_order> rail{
      systems::RailJoint(lim, lim, 20.0, 1)};
  expect_matches_reference(g6, rail, sample<double>(g6, [](auto x) {
                             return std::hypot(x[5], x[0]) - 2.5 + 0.3 * std::sin(x[2] + x[1]) +
                                    0.1 * x[3] * std::cos(x[4]);
                           }));
}

TEST(Solver, StopFlagInterruptsBeforeTheNextStep) {
  const Grid<2> grid = square(21, 1.0);
  auto v = sample<float>(grid, [](auto x) { return std::hypot(x[0], x[1]) - 0.3; });
  std::atomic<bool> stop{false};
  SolveHooks<float> hooks;
  hooks.stop_requested = &stop;
  hooks.on_step = [&](const StepInfo& s) { stop = s.steps == 3; };
  SchemeOptions opt;
  SolveProblem problem;
  const SolveSummary sum =
      solve(grid, systems::SingleIntegrator{}, opt, problem, std::span<float>(v), hooks);
  EXPECT_EQ(sum.reason, StopReason::Interrupted);
  EXPECT_EQ(sum.steps, 3);
  EXPECT_NEAR(sum.final_time, 3 * sum.dt, 1e-12);
}

// A scheme value outside the Schemes list is refused where the scheme is dispatched, before the
// values are touched, never run as another scheme; its name and ghost width are refused too.
TEST(Solver, UnknownSchemeThrowsAtTheDispatchPoint) {
  const Grid<2> grid = square(9, 1.0);
  auto v = sample<double>(grid, [](auto x) { return std::hypot(x[0], x[1]) - 0.3; });
  const auto before = v;
  for (const SpatialScheme bad : {static_cast<SpatialScheme>(7), SpatialScheme::Count}) {
    SchemeOptions opt;
    opt.scheme = bad;
    const std::string expected =
        "scheme = " + std::to_string(int(bad)) + " is not one of upwind1|eno2|weno5";
    try {
      solve(grid, systems::SingleIntegrator{}, opt, SolveProblem{}, std::span<double>(v));
      FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(e.what(), expected);
    }
    EXPECT_EQ(v, before);
    auto reference_stage = [&] {
      reference::euler_stage<systems::SingleIntegrator, double, 2>(
          grid, {}, bad, Dissipation::GlobalLF, Boundary::Extrapolate, ReachMode::Set, {1.0, 1.0},
          v, 0.1);
    };
    EXPECT_THROW(reference_stage(), std::invalid_argument);
    EXPECT_THROW(to_string(bad), std::invalid_argument);
    EXPECT_THROW(ghost_width(bad), std::invalid_argument);
  }
}

// The summary's report names every figure it holds, in one line.
TEST(Solver, SummaryReportsItself) {
  SolveSummary s;
  s.steps = 438;
  s.stages = 1314;
  s.dt = 0.0064012;
  s.final_time = 2.8;
  s.wall_seconds = 1.0534;
  s.last_max_change = 0.0095391;
  EXPECT_EQ(s.report(),
            "reached horizon after 438 steps (1314 stages, dt 0.006401) at s = 2.8; 1.053 s wall; "
            "last max change 0.00954");
  s.reason = StopReason::Interrupted;
  EXPECT_EQ(s.report().rfind("interrupted after 438 steps", 0), 0u) << s.report();
}

TEST(Solver, OptionsValidateNamesTheField) {
  SchemeOptions opt;
  SolveProblem problem;
  opt.cfl = 1.5;
  try {
    opt.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cfl"), std::string::npos);
  }
  opt = {};
  problem.snapshot_times = {0.5, 0.2};
  EXPECT_THROW(problem.validate(), std::invalid_argument);
  const Grid<2> grid = square(5, 1.0);
  std::vector<float> wrong(7);
  EXPECT_THROW(solve(grid, systems::SingleIntegrator{}, SchemeOptions{}, SolveProblem{},
                     std::span<float>(wrong)),
               std::invalid_argument);
}

}  // namespace
}  // namespace hjzones

namespace hjzones {
namespace {

// A solve stopped after some steps and resumed from its checkpoint ends bit for bit where an
// uninterrupted one does, snapshots included.
TEST(Solver, ResumedFromCheckpointMatchesUninterrupted) {
  const Grid<3> grid = air3d_grid(17);
  const systems::Air3D sys;
  const auto l = sample<float>(grid, [&](auto x) { return sys.target(x[0], x[1]); });
  for (int rk : {1, 2, 3}) {
    SchemeOptions opt;
    SolveProblem problem;
    if (rk == 1) opt.scheme = SpatialScheme::Upwind1;  // validate() refuses ENO2 + RK1
    opt.rk_order = rk;
    problem.mode = ReachMode::Tube;
    problem.horizon = 0.4;
    problem.snapshot_times = {0.1, 0.3};
    std::vector<std::vector<float>> snaps_full, snaps_resumed;
    auto full = l;
    SolveHooks<float> h;
    h.on_snapshot = [&](double, std::span<const float> v) {
      snaps_full.emplace_back(v.begin(), v.end());
    };
    const SolveSummary all = solve(grid, sys, opt, problem, std::span<float>(full), h);

    std::atomic<bool> stop{false};
    double saved_time = -1;
    std::vector<float> saved;
    SolveHooks<float> first;
    first.stop_requested = &stop;
    first.on_step = [&](const StepInfo& s) { stop = s.steps == 7; };
    first.on_snapshot = [&](double, std::span<const float> v) {
      snaps_resumed.emplace_back(v.begin(), v.end());
    };
    first.on_checkpoint = [&](double s, std::span<const float> v) {
      saved_time = s;
      saved.assign(v.begin(), v.end());
    };
    auto part = l;
    ASSERT_EQ(solve(grid, sys, opt, problem, std::span<float>(part), first).reason,
              StopReason::Interrupted);
    ASSERT_GT(saved_time, 0.1);  // the first snapshot was taken before the stop
    ASSERT_LT(saved_time, 0.3);

    SolveProblem again = problem;
    again.start_time = saved_time;
    SolveHooks<float> second;
    second.on_snapshot = first.on_snapshot;
    const SolveSummary rest = solve(grid, sys, opt, again, std::span<float>(saved), second);
    EXPECT_EQ(rest.reason, StopReason::ReachedHorizon);
    EXPECT_EQ(7 + rest.steps, all.steps);
    EXPECT_EQ(saved, full) << "rk " << rk;
    EXPECT_EQ(snaps_resumed, snaps_full) << "rk " << rk;
  }
}

}  // namespace
}  // namespace hjzones
