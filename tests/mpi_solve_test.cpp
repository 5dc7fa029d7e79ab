// The distributed solve against the one-process solve, run under mpirun with 1 to 4 ranks: the
// gathered values bit for bit, the ghost exchange, a stop on one rank, and the refusals. Every
// test is collective (all ranks run it); rank 0 compares. A check between collectives is an
// EXPECT, never an ASSERT: a rank returning early would leave the others waiting.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "grid_samples.hpp"

#include "hjzones/mpi_comm.hpp"
#include "hjzones/permuted_system.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/systems/air3d.hpp"
#include "hjzones/systems/rail.hpp"
#include "hjzones/systems/single_integrator.hpp"

namespace hjzones {
namespace {

constexpr double pi = std::numbers::pi;
std::unique_ptr<SlabComm> comm;
}  // namespace

SlabComm* test_comm = nullptr;  // the other test files' view of `comm`

namespace {

using test_fixtures::sample;

// The stored slab of this rank, cut from the whole grid's values row by row (slab.hpp's layout).
template <class T>
std::vector<T> stored_part(const std::vector<T>& all, const SlabShape& shape, const Slab& slab) {
  std::vector<T> out;
  for (int i = slab.stored_begin[0]; i < slab.stored_end[0]; ++i)
    for (int j = slab.stored_begin[1]; j < slab.stored_end[1]; ++j) {
      const auto row = all.begin() + (std::int64_t(i) * shape.rows + j) * shape.row_size;
      out.insert(out.end(), row, row + shape.row_size);
    }
  return out;
}
template <class T, int N>
std::vector<T> stored_part(const std::vector<T>& all, const Grid<N>& grid, const Slab& slab) {
  return stored_part(all, slab_shape(grid, 0), slab);
}

template <class T, int N>
std::vector<T> gathered(const Grid<N>& grid, const SchemeOptions& opt, const std::vector<T>& mine) {
  std::vector<T> all(comm->rank() == 0 ? grid.size() : 0);
  comm->gather_owned(mine.data(), sizeof(T), slab_shape(grid, ghost_width(opt.scheme)),
                     comm->rank() == 0 ? all.data() : nullptr);
  return all;
}

// A zone's joint system, stored permuted, with the first axis y_R split into slabs of 1 or 2
// planes on 4 ranks (thinner than every scheme's ghost width but upwind1's, whose 4 ranks store
// least as 2 x 2 with psi_E).
const Grid<6> rail_grid(std::array<Axis, 6>{
    Axis{"y_R", "m", -8, 8, 7, false}, Axis{"psi_E", "rad", -0.4, 2.0, 4, false},
    Axis{"psi_C", "rad", -pi, pi, 6, true}, Axis{"v_E", "m/s", 0, 10, 3, false},
    Axis{"v_C", "m/s", 0, 10, 4, false}, Axis{"x_R", "m", -10, 10, 9, false}});
// The same with y_R of 3 nodes (an axis' fewest): on 4 ranks psi_E is cut too (2 x 2 ranges of 1
// or 2 nodes), for upwind1 on 2 and 3 ranks psi_E alone.
const Grid<6> rail_grid_short(std::array<Axis, 6>{
    Axis{"y_R", "m", -8, 8, 3, false}, Axis{"psi_E", "rad", -0.4, 2.0, 4, false},
    Axis{"psi_C", "rad", -pi, pi, 6, true}, Axis{"v_E", "m/s", 0, 10, 3, false},
    Axis{"v_C", "m/s", 0, 10, 4, false}, Axis{"x_R", "m", -10, 10, 9, false}});
const systems::VehicleLimits limits{.speed_max = 10};
const PermutedSystem<systems::RailJoint, systems::RailJoint::storage_order> rail{
    systems::RailJoint(limits, limits, 20.0, 1)};

double rail_target(const std::array<double, 6>& x) {
  return std::hypot(x[5], x[0]) - 2.5 + 0.3 * std::sin(x[2] + x[1]) + 0.1 * x[3] * std::cos(x[4]);
}

// A time-varying target and a constraint that read the global indices they are given.
SolveHooks<float> rail_hooks(double& now) {
  SolveHooks<float> hooks;
  hooks.target_at = [&now](double s) { now = s; };
  hooks.target_line = [&now](std::span<const int> idx, std::span<float> g) {
    for (std::size_t i = 0; i < g.size(); ++i)
      g[i] = float(0.4 * idx[0] + 0.2 * idx[1] - 0.1 * idx[4] + 0.05 * double(i) - 2.0 + now);
  };
  hooks.constraint_line = [](std::span<const int> idx, std::span<float> c) {
    for (std::size_t i = 0; i < c.size(); ++i)
      c[i] = (idx[0] == 3 || idx[1] == 2) && i < 3 ? 0.5f : -1e9f;
  };
  return hooks;
}

TEST(DistributedSolve, RailMatchesOneProcessBitForBitForEverySchemeAndFlux) {
  for (const Grid<6>* grid : {&rail_grid, &rail_grid_short}) {
    const auto l = sample<float>(*grid, rail_target);
    for (const SpatialScheme scheme : Schemes::ids)
      for (const Dissipation d : {Dissipation::LocalLF, Dissipation::Godunov})
        for (const ReachMode mode : {ReachMode::Set, ReachMode::Tube}) {
          SchemeOptions opt;
          opt.scheme = scheme;
          opt.dissipation = d;
          opt.rk_order = scheme == SpatialScheme::Upwind1 ? 1
                         : scheme == SpatialScheme::ENO2  ? 2
                                                          : 3;
          opt.boundary = Boundary::Constant;
          opt.bounded = true;
          opt.threads = 1;
          SolveProblem problem;
          problem.mode = mode;
          problem.horizon = 0.3;
          double now = 0;
          auto one = l;
          const SolveSummary single =
              solve(*grid, rail, opt, problem, std::span<float>(one), rail_hooks(now));
          const Slab slab = solve_slab(*grid, opt, comm->ranks(), comm->rank());
          auto mine = stored_part(l, *grid, slab);
          double mine_now = 0;
          const SolveSummary split = solve_distributed(
              *grid, rail, opt, problem, std::span<float>(mine), *comm, rail_hooks(mine_now));
          EXPECT_EQ(split.steps, single.steps);
          EXPECT_EQ(split.dt, single.dt);
          EXPECT_EQ(split.last_max_change, single.last_max_change);
          const auto all = gathered(*grid, opt, mine);
          if (comm->rank() == 0) {
            EXPECT_EQ(0, std::memcmp(all.data(), one.data(), one.size() * sizeof(float)))
                << to_string(scheme) << " " << to_string(d) << " " << to_string(mode) << " on "
                << slab.split[0] << " x " << slab.split[1] << " ranks";
          }
        }
  }
}

TEST(DistributedSolve, Air3DTubeWithExtrapolatedFacesMatchesOneProcess) {
  const Grid<3> grid(std::array<Axis, 3>{Axis{"x", "m", -6, 20, 13, false},
                                         Axis{"y", "m", -10, 10, 15, false},
                                         Axis{"psi", "rad", 0, 2 * pi, 16, true}});
  const systems::Air3D sys;
  const auto l = sample<double>(grid, [&](auto x) { return sys.target(x[0], x[1]); });
  for (const Dissipation d : {Dissipation::GlobalLF, Dissipation::LocalLF}) {
    SchemeOptions opt;
    opt.dissipation = d;
    opt.boundary = Boundary::Extrapolate;
    opt.threads = 2;
    SolveProblem problem;
    problem.mode = ReachMode::Tube;
    problem.horizon = 1.0;
    auto one = l;
    solve(grid, sys, opt, problem, std::span<double>(one));
    auto mine = stored_part(l, grid, solve_slab(grid, opt, comm->ranks(), comm->rank()));
    solve_distributed(grid, sys, opt, problem, std::span<double>(mine), *comm);
    const auto all = gathered(grid, opt, mine);
    if (comm->rank() == 0) {
      EXPECT_EQ(0, std::memcmp(all.data(), one.data(), one.size() * sizeof(double)));
    }
  }
}

// A grid of rank 2 (its second axis the contiguous one, never cut): the first axis alone.
TEST(DistributedSolve, SingleIntegratorOnAGridOfRankTwoMatchesOneProcess) {
  const Grid<2> grid(
      std::array<Axis, 2>{Axis{"x", "m", -2, 2, 23, false}, Axis{"y", "m", -2, 2, 19, false}});
  const systems::SingleIntegrator sys;
  const auto l = sample<float>(grid, [](auto x) { return std::hypot(x[0], x[1]) - 0.5; });
  SchemeOptions opt;
  opt.scheme = SpatialScheme::WENO5;
  opt.rk_order = 3;
  opt.threads = 1;
  SolveProblem problem;
  problem.mode = ReachMode::Tube;
  problem.horizon = 0.5;
  auto one = l;
  solve(grid, sys, opt, problem, std::span<float>(one));
  const Slab slab = solve_slab(grid, opt, comm->ranks(), comm->rank());
  EXPECT_EQ(slab.split[1], 1);
  auto mine = stored_part(l, grid, slab);
  solve_distributed(grid, sys, opt, problem, std::span<float>(mine), *comm);
  const auto all = gathered(grid, opt, mine);
  if (comm->rank() == 0) {
    EXPECT_EQ(0, std::memcmp(all.data(), one.data(), one.size() * sizeof(float)));
  }
}

// Every stored entry holds its global flat index after the exchange, ghosts included, for slabs
// thinner than the ghost width, along the first axis and, when the split cuts it too, along
// the second too (where the corners, ghosts along both, stay as they were: no stencil reads them).
TEST(DistributedSolve, GhostExchangeFillsEveryStoredNodeFromItsOwner) {
  const double untouched = -1;
  for (const int ghost : {1, 2, 3})
    for (const auto& [planes, rows] :
         {std::pair{std::max(comm->ranks(), 5), 1}, std::pair{2, 5}, std::pair{1, 6}}) {
      const SlabShape shape{planes, rows, 6, ghost};
      const Slab slab = slab_of(shape, comm->ranks(), comm->rank());
      std::vector<double> v(slab.stored_size(), untouched);
      auto global = [&](int i, int j, std::int64_t r) {
        return double((std::int64_t(i) * rows + j) * shape.row_size + r);
      };
      for (int i = slab.begin[0]; i < slab.end[0]; ++i)
        for (int j = slab.begin[1]; j < slab.end[1]; ++j)
          for (std::int64_t r = 0; r < shape.row_size; ++r)
            v[std::size_t(slab.local(i, j) + r)] = global(i, j, r);
      comm->exchange_ghosts(v.data(), sizeof(double), shape);
      std::int64_t wrong = 0;
      for (int i = slab.stored_begin[0]; i < slab.stored_end[0]; ++i)
        for (int j = slab.stored_begin[1]; j < slab.stored_end[1]; ++j) {
          const bool corner =
              (i < slab.begin[0] || i >= slab.end[0]) && (j < slab.begin[1] || j >= slab.end[1]);
          for (std::int64_t r = 0; r < shape.row_size; ++r)
            wrong += v[std::size_t(slab.local(i, j) + r)] != (corner ? untouched : global(i, j, r));
        }
      EXPECT_EQ(wrong, 0) << "ghost " << ghost << ", " << planes << " x " << rows << " nodes on "
                          << slab.split[0] << " x " << slab.split[1] << " ranks";
    }
}

// A stop requested on the last rank only stops every rank after the same step, each with its
// checkpoint; resumed from those, the solve ends where the uninterrupted one does, bit for bit.
TEST(DistributedSolve, StopOnOneRankStopsAllAndTheirCheckpointsResumeBitForBit) {
  for (const Grid<6>* grid : {&rail_grid, &rail_grid_short}) {
    const auto l = sample<float>(*grid, rail_target);
    SchemeOptions opt;
    opt.scheme = SpatialScheme::ENO2;
    opt.dissipation = Dissipation::Godunov;
    opt.threads = 1;
    SolveProblem problem;
    problem.horizon = 0.6;
    const Slab slab = solve_slab(*grid, opt, comm->ranks(), comm->rank());
    auto whole = stored_part(l, *grid, slab);
    const SolveSummary full =
        solve_distributed(*grid, rail, opt, problem, std::span<float>(whole), *comm);

    std::atomic<bool> stop{false};
    std::vector<float> checkpoint;
    double checkpoint_time = -1;
    SolveHooks<float> hooks;
    hooks.stop_requested = &stop;
    hooks.on_step = [&](const StepInfo& s) {
      if (comm->rank() == comm->ranks() - 1 && s.steps == 3) stop = true;
    };
    hooks.on_checkpoint = [&](double s, std::span<const float> v) {
      checkpoint.assign(v.begin(), v.end());
      checkpoint_time = s;
    };
    auto part = stored_part(l, *grid, slab);
    const SolveSummary first =
        solve_distributed(*grid, rail, opt, problem, std::span<float>(part), *comm, hooks);
    EXPECT_EQ(first.reason, StopReason::Interrupted);
    EXPECT_EQ(first.steps, 3);
    EXPECT_EQ(checkpoint.size(), std::size_t(slab.stored_size()));
    EXPECT_EQ(checkpoint_time, first.final_time);
    checkpoint.resize(slab.stored_size());
    problem.start_time = checkpoint_time;
    const SolveSummary rest =
        solve_distributed(*grid, rail, opt, problem, std::span<float>(checkpoint), *comm);
    EXPECT_EQ(first.steps + rest.steps, full.steps);
    for (int p = 0; p < slab.owned(0); ++p)
      EXPECT_EQ(0,
                std::memcmp(checkpoint.data() + slab.owned_run(p), whole.data() + slab.owned_run(p),
                            std::size_t(slab.owned_run_size()) * sizeof(float)));
  }
}

TEST(DistributedSolve, RefusesAValuesArrayOfTheWrongSize) {
  SchemeOptions opt;
  SolveProblem problem;
  problem.horizon = 0.1;
  std::vector<float> v(10);
  try {
    solve_distributed(rail_grid, rail, opt, problem, std::span<float>(v), *comm);
    FAIL() << "a slab of the wrong size was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("slab of the grid"), std::string::npos) << e.what();
  }
}

// A periodic axis is never cut (its ghosts would wrap around to another rank's far face): with
// a periodic first axis the ranks cut the second alone, with a periodic second the first alone,
// bit for bit as one process; where the other axis' 3 nodes cannot hold them (4 ranks), they are
// refused with the axes named.
TEST(DistributedSolve, APeriodicAxisIsNeverCut) {
  const Axis psi{"psi", "rad", 0, 2 * pi, 16, true}, x{"x", "m", -6, 20, 3, false},
      y{"y", "m", -10, 10, 5, false};
  const Grid<3> periodic_first(std::array<Axis, 3>{psi, x, y}),
      periodic_second(std::array<Axis, 3>{x, psi, y});
  SchemeOptions opt;
  opt.threads = 1;
  SolveProblem problem;
  problem.horizon = 0.2;
  for (const Grid<3>* grid : {&periodic_first, &periodic_second}) {
    const bool first = grid == &periodic_first;
    const auto l = sample<float>(
        *grid, [](auto p) { return std::hypot(p[1], p[2]) - 4 + 0.5 * std::sin(p[0]); });
    if (comm->ranks() > 3) {
      std::vector<float> w(grid->size());
      try {
        solve_distributed(*grid, systems::Air3D{}, opt, problem, std::span<float>(w), *comm);
        ADD_FAILURE() << "4 ranks accepted";
      } catch (const std::invalid_argument& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(first ? "16 (periodic: never cut) x 3 nodes; 4 ranks"
                               : "3 x 16 (periodic: never cut) nodes; 4 ranks"),
                  std::string::npos)
            << m;
        EXPECT_NE(m.find(first ? "psi, x" : "x, psi"), std::string::npos) << m;
      }
      continue;
    }
    const Slab slab = solve_slab(*grid, opt, comm->ranks(), comm->rank());
    EXPECT_EQ(slab.split[first ? 0 : 1], 1);
    auto one = l;
    solve(*grid, systems::Air3D{}, opt, problem, std::span<float>(one));
    auto mine = stored_part(l, *grid, slab);
    solve_distributed(*grid, systems::Air3D{}, opt, problem, std::span<float>(mine), *comm);
    const auto all = gathered(*grid, opt, mine);
    if (comm->rank() == 0) {
      EXPECT_EQ(0, std::memcmp(all.data(), one.data(), one.size() * sizeof(float)))
          << (first ? "periodic first axis" : "periodic second axis");
    }
  }
}

}  // namespace
}  // namespace hjzones

int main(int argc, char** argv) {
  hjzones::MpiSession mpi(argc, argv);
  hjzones::comm = hjzones::mpi_world_comm();
  hjzones::test_comm = hjzones::comm.get();
  ::testing::InitGoogleTest(&argc, argv);
  // Only rank 0 prints; every rank's failures still fail its exit code.
  if (hjzones::comm->rank() != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int result = RUN_ALL_TESTS();
  hjzones::comm.reset();
  return result;
}
