// Backward reachability solve: integrate dV/ds = H(x, grad V) (or min(H, 0) for a tube) in the
// time-to-go s from V(., 0) = target, over [0, horizon], with TVD Runge-Kutta time stepping
// (docs/numerics.md: the sign convention, the schemes, the boundaries).
//
// Memory: the caller's value array plus 1 work array (RK1, RK2) or 2 (RK3) of its size (the grid,
// or in a distributed solve the rank's slab, slab.hpp); per thread (2 N + 2 g (N - 1) + 3) lines of
// the contiguous axis. Nothing else is grid-sized.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <omp.h>

#include "hjzones/aligned_array.hpp"
#include "hjzones/axis_tables.hpp"
#include "hjzones/detail/stage_kernel.hpp"
#include "hjzones/grid.hpp"
#include "hjzones/line_function.hpp"
#include "hjzones/schemes.hpp"
#include "hjzones/slab.hpp"
#include "hjzones/solve_summary.hpp"
#include "hjzones/solver_options.hpp"
#include "hjzones/system.hpp"

namespace hjzones {

template <class T>
struct SolveHooks {
  // A time-varying target g(., s): V <- min(V, g(., s)) at the end of every step, fused into
  // the step's last Runge-Kutta stage (no extra pass over the grid). target_at(s) is called
  // once per step, before that stage, with the step's new time-to-go s; then target_line(idx,
  // g) fills g with the target on the grid line whose slow indices (axes 0..N-2) are idx. It is
  // called from the solver's threads at once, so it must only read what target_at prepared.
  std::function<void(double s)> target_at;
  LineFunction<T> target_line;
  // A state constraint c(x) <= 0 that trajectories must keep until they reach the target
  // (reach-avoid): V <- max(V, c) after the target's imposition, in the same pass. Filled like
  // target_line; c does not vary with s. The initial values should already satisfy V >= c.
  LineFunction<T> constraint_line;
  // When the solve lands on one of SolveProblem::snapshot_times.
  std::function<void(double s, std::span<const T> values)> on_snapshot;
  // After every step (progress display).
  std::function<void(const StepInfo&)> on_step;
  // Polled once per step; when it reads true the solve stops with StopReason::Interrupted.
  const std::atomic<bool>* stop_requested = nullptr;
  // Receives V at time-to-go s, a state from which SolveProblem::start_time = s resumes the
  // solve bit for bit: after a step once `checkpoint_every_seconds` of wall time have passed
  // since the last one (0: never on time), and when the solve is interrupted.
  std::function<void(double s, std::span<const T> values)> on_checkpoint;
  double checkpoint_every_seconds = 0;
};

// What a split of `grid` needs (slab.hpp): its first two axes, unless the second is the
// contiguous one (never cut), with `ghost` ghost nodes.
template <int N>
SlabShape slab_shape(const Grid<N>& grid, int ghost) {
  if constexpr (N >= 3)
    return {grid.points(0),
            grid.points(1),
            grid.stride(1),
            ghost,
            {grid.axis(0).periodic, grid.axis(1).periodic}};
  else
    return {grid.points(0), 1, grid.stride(0), ghost, {grid.axis(0).periodic, false}};
}

// The grid lines whose nodes `slab` owns, in its stored array (a grid of rank 1 is one line: its
// first axis is its contiguous one, which a slab cannot split).
template <int N>
detail::LineBox<N> slab_lines(const Grid<N>& grid, const Slab& slab) {
  detail::LineBox<N> box = detail::LineBox<N>::whole(grid);
  if constexpr (N > 1) {
    for (int a = 0; a < 2 && a + 1 < N; ++a)
      box.lo[a] = slab.begin[a], box.hi[a] = slab.end[a], box.stored_lo[a] = slab.stored_begin[a];
    box.stride[0] = slab.plane_stride();
  }
  return box;
}

// Every grid line `slab` stores (owned and ghost), numbered as its stored array holds them:
// line l starts at local index l * n, n the contiguous axis' points.
template <int N>
detail::LineBox<N> slab_stored_lines(const Grid<N>& grid, const Slab& slab) {
  detail::LineBox<N> box = slab_lines(grid, slab);
  for (int a = 0; a < 2 && a + 1 < N; ++a)
    box.lo[a] = slab.stored_begin[a], box.hi[a] = slab.stored_end[a];
  return box;
}

// Largest sum_k alpha_k(x) / h_k over the grid (local LF, Godunov) or sum_k max_x alpha_k(x) / h_k
// (global LF), and the per-axis maxima max_x alpha_k(x): the CFL rate of each numerical
// Hamiltonian. One pass over the coordinates only. With `comm`, each rank passes over the lines of
// its own slab and the maxima are taken over the ranks (exact: the same result as one process).
template <class Sys, class T, int N>
std::pair<double, std::array<T, N>> dissipation_bounds(const Grid<N>& grid, const Sys& sys,
                                                       const AxisTables<T, N>& tab, Dissipation d,
                                                       int threads, const Slab* slab = nullptr,
                                                       SlabComm* comm = nullptr) {
  const int n = grid.points(N - 1);
  const detail::LineBox<N> box = slab ? slab_lines(grid, *slab) : detail::LineBox<N>::whole(grid);
  const std::int64_t lines = box.lines();
  std::array<T, N> amax{};
  double local_max = 0;
#pragma omp parallel num_threads(threads)
  {
    std::array<T, N> mine{};
    double local = 0;
#pragma omp for schedule(static) nowait
    for (std::int64_t line = 0; line < lines; ++line) {
      Point<T, N> pt{};
      const std::array<int, N> idx = box.indices(line);
      for (int k = 0; k + 1 < N; ++k) tab.fill(pt, k, idx[k]);
      for (int i = 0; i < n; ++i) {
        tab.fill(pt, N - 1, i);
        const std::array<T, N> a = sys.template partial_bounds<T>(pt);
        double s = 0;
        for (int k = 0; k < N; ++k) {
          mine[k] = std::max(mine[k], a[k]);
          s += double(a[k]) / grid.spacing(k);
        }
        local = std::max(local, s);
      }
    }
#pragma omp critical
    {
      for (int k = 0; k < N; ++k) amax[k] = std::max(amax[k], mine[k]);
      local_max = std::max(local_max, local);
    }
  }
  if (comm) {
    std::array<double, N + 1> m{};
    for (int k = 0; k < N; ++k) m[k] = double(amax[k]);
    m[N] = local_max;
    comm->max_all(m);
    for (int k = 0; k < N; ++k) amax[k] = T(m[k]);
    local_max = m[N];
  }
  double global_sum = 0;
  for (int k = 0; k < N; ++k) global_sum += double(amax[k]) / grid.spacing(k);
  return {d == Dissipation::GlobalLF ? global_sum : local_max, amax};
}

// The steps a solve takes with CFL step dt from problem.start_time to problem.horizon, landing
// on each snapshot time (the stepping loop of solve_with, counted without running it).
inline double count_steps(const SolveProblem& problem, double dt) {
  double steps = 0, s = problem.start_time;
  auto interval = [&](double stop) {
    if (stop <= s) return;
    steps += std::max(1.0, std::ceil((stop - s) / (dt * (1 + 1e-9))));
    s = stop;
  };
  for (double t : problem.snapshot_times) interval(t);
  interval(problem.horizon);
  return steps;
}

// The CFL time step of `scheme` on `grid` and the steps of `problem`, from one pass over the
// coordinates (nothing grid-sized is allocated).
struct StepEstimate {
  double dt = 0;
  double steps = 0;
};
template <class Sys, int N>
StepEstimate estimate_steps(const Grid<N>& grid, const Sys& sys, const SchemeOptions& scheme,
                            const SolveProblem& problem) {
  const int threads = team_size(scheme.threads, "solve");
  const AxisTables<float, N> tab(grid);
  const double rate = dissipation_bounds(grid, sys, tab, scheme.dissipation, threads).first;
  const double dt = rate > 0 ? scheme.cfl / rate : problem.horizon;
  return {dt, count_steps(problem, dt)};
}

// Throws std::invalid_argument when `problem` solved with CFL step dt would take more than
// scheme.step_limit steps; `what` names the solve.
inline void check_step_limit(const SchemeOptions& scheme, const SolveProblem& problem, double dt,
                             const std::string& what) {
  const double steps = count_steps(problem, dt);
  if (!(steps <= scheme.step_limit))
    throw std::invalid_argument(fmt::format(
        "{}: the CFL step dt = {:.3g} s needs about {:.3g} steps to reach the horizon {:.6g} s, "
        "more than step_limit = {:.0f}; check the horizon, speed, steering and cfl values, or "
        "raise the limit (--step-limit, or solver.step_limit in a scenario)",
        what, dt, steps, problem.horizon, scheme.step_limit));
}

// Entries of a value array that are NaN or infinite, counted in parallel (threads 0: OpenMP's
// default). The solver refuses such input; a file holding any is damaged or from a failed solve.
template <class T>
std::int64_t count_non_finite(std::span<const T> v, int threads = 0) {
  std::int64_t bad = 0;
  const int team = team_size(threads, "count_non_finite");
#pragma omp parallel for num_threads(team) reduction(+ : bad) schedule(static)
  for (std::int64_t i = 0; i < std::int64_t(v.size()); ++i) bad += !std::isfinite(v[i]);
  return bad;
}

namespace detail {

// With `comm` (a distributed solve), `values` is this rank's stored slab (slab.hpp): its owned
// nodes are updated, its ghosts refreshed from the neighbours after every stage, and every
// decision (the step, stopping, a checkpoint, the change) is taken alike on all ranks.
template <class Scheme, Dissipation D, class Sys, class T, int N>
SolveSummary solve_with(const Grid<N>& grid, const Sys& sys, const SchemeOptions& scheme,
                        const SolveProblem& problem, std::span<T> values,
                        const SolveHooks<T>& hooks, SlabComm* comm) {
  constexpr int g = Scheme::ghost_width;
  const auto start = std::chrono::steady_clock::now();
  const int threads = team_size(scheme.threads, "solve");
  const SlabShape shape = slab_shape(grid, g);
  const Slab slab = slab_of(shape, comm ? comm->ranks() : 1, comm ? comm->rank() : 0);
  const AxisTables<T, N> tab(grid);
  const auto [rate, alpha] = dissipation_bounds(grid, sys, tab, D, threads, &slab, comm);
  const double cfl_dt = rate > 0 ? scheme.cfl / rate : problem.horizon;
  check_step_limit(scheme, problem, cfl_dt, "solve");
  std::int64_t bad = 0;
  for (int p = 0; p < slab.owned(0); ++p)
    bad += count_non_finite(
        std::span<const T>(values.data() + slab.owned_run(p), slab.owned_run_size()), threads);
  if (comm) comm->sum_all(std::span<std::int64_t>(&bad, 1));
  if (bad)
    throw std::invalid_argument(fmt::format(
        "solve: the initial values hold {} non-finite entries (NaN or infinity) of {}; the "
        "target overflows on this grid (check the axis bounds)",
        bad, grid.size()));
  const StageKernel<Scheme, D, Sys, T, N> kernel(
      grid, sys, tab, alpha, problem.mode, scheme.boundary, scheme.bounded, slab_lines(grid, slab));
  // The ghosts of `a`, from the ranks that own them.
  auto exchange = [&](T* a) {
    if (comm) comm->exchange_ghosts(a, sizeof(T), shape);
  };
  // One stage into `out`, then its ghosts from the neighbours. On several ranks the owned nodes
  // that the neighbours store as ghosts (the g nodes at each face of a cut axis that faces one)
  // are computed first and sent while the rest of the slab is: the values do not change, the
  // exchange's time hides behind the interior's (docs/cluster.md).
  const bool overlap = comm && comm->ranks() > 1;
  const detail::LineBox<N>& owned = kernel.box();
  // The interior [inner_begin_a, inner_end_a) of cut axis a = 0, 1: g nodes in from a face with
  // a neighbour (axis 1 a line axis only from rank 3 on: a grid of rank 2 is cut along axis 0).
  constexpr int cut_axes = N >= 3 ? 2 : 1;
  std::array<int, 2> inner_begin = slab.begin, inner_end = slab.end;
  const std::array<int, 2> nodes{shape.planes, shape.rows};
  for (int a = 0; a < cut_axes && overlap; ++a) {
    if (slab.begin[a] > 0) inner_begin[a] = std::min(slab.end[a], slab.begin[a] + g);
    inner_end[a] = slab.end[a] < nodes[a] ? std::max(inner_begin[a], slab.end[a] - g) : slab.end[a];
  }
  const detail::LineBox<N> middle = owned.cut(0, inner_begin[0], inner_end[0]);
  // The nodes [begin, end) of axis 1 within the middle; nothing when it is not a line axis.
  auto along_1 = [&](int begin, int end) {
    return cut_axes == 2 ? middle.cut(1, begin, end) : owned.cut(0, 0, 0);
  };
  const std::array<detail::LineBox<N>, 4> faces{
      owned.cut(0, slab.begin[0], inner_begin[0]), owned.cut(0, inner_end[0], slab.end[0]),
      along_1(slab.begin[1], inner_begin[1]), along_1(inner_end[1], slab.end[1])};
  const detail::LineBox<N> interior =
      cut_axes == 2 ? middle.cut(1, inner_begin[1], inner_end[1]) : middle;
  const std::function<void()> poll = [&] { comm->progress_exchange(); };
  auto stage = [&](const T* in, const T* base, T* out, const T* old, StageCoefficients<T> c,
                   const LineFunction<T>* target, const LineFunction<T>* constraint) {
    if (!overlap) {
      const T change = kernel.run(in, base, out, old, c, threads, target, constraint);
      exchange(out);
      return change;
    }
    auto lines = [&](const detail::LineBox<N>& part, const std::function<void()>* p) {
      return kernel.run_lines(part, in, base, out, old, c, threads, target, constraint, p);
    };
    T change = 0;
    for (const detail::LineBox<N>& face : faces) change = std::max(change, lines(face, nullptr));
    comm->start_exchange(out, sizeof(T), shape);
    change = std::max(change, lines(interior, &poll));
    comm->finish_exchange();
    return change;
  };
  // Whether any rank's flag is set.
  auto any = [&](bool flag) {
    double f = flag;
    if (comm) comm->max_all(std::span<double>(&f, 1));
    return f > 0;
  };

  const std::size_t size = values.size();
  AlignedArray<T> work1(size), work2(scheme.rk_order == 3 ? size : 0);
  T* u = values.data();
  T* b = work1.data();
  T* cbuf = work2.data();
  exchange(u);

  SolveSummary sum;
  sum.dt = cfl_dt;
  double s = problem.start_time;
  std::size_t next_snap = 0;
  while (next_snap < problem.snapshot_times.size() && problem.snapshot_times[next_snap] <= s)
    ++next_snap;
  auto last_checkpoint = start;
  while (s < problem.horizon) {
    if (sum.steps >= problem.max_steps) {
      sum.reason = StopReason::MaxSteps;
      break;
    }
    if (any(hooks.stop_requested && hooks.stop_requested->load())) {
      sum.reason = StopReason::Interrupted;
      if (hooks.on_checkpoint) hooks.on_checkpoint(s, std::span<const T>(u, size));
      break;
    }
    const double stop = next_snap < problem.snapshot_times.size()
                            ? problem.snapshot_times[next_snap]
                            : problem.horizon;
    // Land exactly on `stop`; avoid a sliver step when rounding leaves a tiny remainder.
    const bool lands = stop - s <= sum.dt * (1 + 1e-9);
    const double step = lands ? stop - s : sum.dt;
    const double s_next = lands ? stop : s + step;
    const T dt = T(step);
    const LineFunction<T>* target = hooks.target_line ? &hooks.target_line : nullptr;
    const LineFunction<T>* constraint = hooks.constraint_line ? &hooks.constraint_line : nullptr;
    if (target && hooks.target_at) hooks.target_at(s_next);
    T change = 0;
    switch (scheme.rk_order) {
      case 1:  // u_new = u + dt F(u); ping-pong between u and b
        change = stage(u, u, b, u, {0, 1, dt}, target, constraint);
        std::swap(u, b);
        break;
      case 2:  // b = u + dt F(u); u = (u + b + dt F(b)) / 2
        stage(u, u, b, nullptr, {0, 1, dt}, nullptr, nullptr);
        change = stage(b, u, u, u, {T(0.5), T(0.5), dt}, target, constraint);
        break;
      default:  // b = u + dt F(u); c = (3u + b + dt F(b)) / 4; u = (u + 2 (c + dt F(c))) / 3
        stage(u, u, b, nullptr, {0, 1, dt}, nullptr, nullptr);
        stage(b, u, cbuf, nullptr, {T(0.75), T(0.25), dt}, nullptr, nullptr);
        change = stage(cbuf, u, u, u, {T(1.0 / 3), T(2.0 / 3), dt}, target, constraint);
    }
    sum.stages += scheme.rk_order;
    s = s_next;
    ++sum.steps;
    // A checkpoint is due once checkpoint_every_seconds have passed on any rank's clock.
    const auto now = std::chrono::steady_clock::now();
    std::array<double, 2> step_state{
        double(change), hooks.on_checkpoint && hooks.checkpoint_every_seconds > 0 &&
                                s < problem.horizon &&
                                std::chrono::duration<double>(now - last_checkpoint).count() >=
                                    hooks.checkpoint_every_seconds
                            ? 1.0
                            : 0.0};
    if (comm) comm->max_all(step_state);
    sum.last_max_change = step_state[0];
    // The kernel reports an infinite change when a new value is not finite.
    if (!std::isfinite(sum.last_max_change))
      throw std::runtime_error(fmt::format(
          "solve: the values became non-finite (NaN or infinity) at step {} (time-to-go s = "
          "{:.6g}, dt = {:.3g}); the dynamics overflow on this grid (check the axis bounds and "
          "the speed limits)",
          sum.steps, s, step));
    std::span<T> current(u, size);
    if (lands && next_snap < problem.snapshot_times.size()) {
      if (hooks.on_snapshot) hooks.on_snapshot(s, current);
      ++next_snap;
    }
    if (hooks.on_step) hooks.on_step({sum.steps, s, problem.horizon, step});
    if (step_state[1] > 0) {
      hooks.on_checkpoint(s, current);
      last_checkpoint = now;
    }
  }
  if (u != values.data()) std::copy_n(u, size, values.data());
  sum.final_time = s;
  sum.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sum;
}

// The schemes and numerical Hamiltonians dispatched, once, to a compile-time kernel; a value
// outside their lists, or the Godunov flux for a system that is not separable, throws
// std::invalid_argument.
template <class Sys, class T, int N>
SolveSummary dispatch_solve(const Grid<N>& grid, const Sys& sys, const SchemeOptions& scheme,
                            const SolveProblem& problem, std::span<T> values,
                            const SolveHooks<T>& hooks, SlabComm* comm) {
  auto with = [&]<class S, Dissipation D>() {
    return solve_with<S, D>(grid, sys, scheme, problem, values, hooks, comm);
  };
  return with_scheme(scheme.scheme, [&]<class S>() {
    switch (scheme.dissipation) {
      case Dissipation::GlobalLF:
        return with.template operator()<S, Dissipation::GlobalLF>();
      case Dissipation::LocalLF:
        return with.template operator()<S, Dissipation::LocalLF>();
      case Dissipation::Godunov:
        if constexpr (SeparableSystem<Sys, T>)
          return with.template operator()<S, Dissipation::Godunov>();
        else
          throw std::invalid_argument(
              "dissipation = godunov needs a separable system (one that declares rate_ranges, "
              "system.hpp); this system is not: use global or local");
    }
    throw std::invalid_argument("dissipation = " + std::to_string(int(scheme.dissipation)) +
                                " is not one of " + std::string(dissipation_names));
  });
}

}  // namespace detail

// Solves `problem` in place with `scheme`: `values` holds the target l on entry and
// V(., s_final) on return.
template <class Sys, class T, int N>
requires System<Sys, T> &&(Sys::dimension == N) SolveSummary
    solve(const Grid<N>& grid, const Sys& sys, const SchemeOptions& scheme,
          const SolveProblem& problem, std::span<T> values, const SolveHooks<T>& hooks = {}) {
  scheme.validate();
  problem.validate();
  if (values.size() != static_cast<std::size_t>(grid.size()))
    throw std::invalid_argument("solve: values has " + std::to_string(values.size()) +
                                " entries, the grid has " + std::to_string(grid.size()));
  return detail::dispatch_solve(grid, sys, scheme, problem, values, hooks, nullptr);
}

// The slab of `grid` (slab.hpp) that rank `rank` of `ranks` stores in a distributed solve with
// `scheme`: its ghosts are the scheme's ghost width. Throws std::invalid_argument, naming the
// axes, when the ranks do not fit the grid (slab_of; a periodic axis is never cut).
template <int N>
Slab solve_slab(const Grid<N>& grid, const SchemeOptions& scheme, int ranks, int rank) {
  try {
    return slab_of(slab_shape(grid, ghost_width(scheme.scheme)), ranks, rank);
  } catch (const std::invalid_argument& e) {
    std::string axes = grid.axis(0).name;
    if constexpr (N >= 3) axes += ", " + grid.axis(1).name;
    throw std::invalid_argument(fmt::format("solve: {} (the first two axes: {})", e.what(), axes));
  }
}

// solve() with the grid split among the ranks of `comm` along its first two axes (slab.hpp):
// every rank calls it with the same arguments but `values`, its
// stored slab (solve_slab(grid, scheme, comm.ranks(), comm.rank()): the target on its owned and
// ghost nodes on entry, V on return). The owned nodes come out bit for bit as one process computes
// them (the same per-node arithmetic; every reduction a maximum or an integer sum). The hooks run
// on every rank, with global grid indices (target_line, constraint_line) and the rank's stored slab
// (on_snapshot, on_checkpoint, both on every rank at once); a stop requested on any rank stops them
// all. A periodic axis is never cut, and a grid of rank 1 not at all (one rank only).
template <class Sys, class T, int N>
requires System<Sys, T> &&(Sys::dimension == N) SolveSummary
    solve_distributed(const Grid<N>& grid, const Sys& sys, const SchemeOptions& scheme,
                      const SolveProblem& problem, std::span<T> values, SlabComm& comm,
                      const SolveHooks<T>& hooks = {}) {
  scheme.validate();
  problem.validate();
  if (comm.ranks() > 1 && N == 1)
    throw std::invalid_argument(
        "solve: a distributed solve splits the grid's first axis into slabs of grid lines; a "
        "grid of rank 1 is a single line");
  const Slab slab = solve_slab(grid, scheme, comm.ranks(), comm.rank());
  if (values.size() != static_cast<std::size_t>(slab.stored_size()))
    throw std::invalid_argument(fmt::format(
        "solve: values has {} entries, rank {}'s slab of the grid (nodes {} to {} of axis {} "
        "and {} to {} of the next, with its ghosts) has {}",
        values.size(), comm.rank(), slab.stored_begin[0], slab.stored_end[0] - 1, grid.axis(0).name,
        slab.stored_begin[1], slab.stored_end[1] - 1, slab.stored_size()));
  return detail::dispatch_solve(grid, sys, scheme, problem, values, hooks, &comm);
}

}  // namespace hjzones
