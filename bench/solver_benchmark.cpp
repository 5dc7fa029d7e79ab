// Throughput of one Runge-Kutta stage of the fast line kernel (detail::StageKernel::run, float32,
// global Lax-Friedrichs, set mode) on 3D, 5D and 6D grids, for every spatial scheme and 1 and 2
// threads, next to the plain single-threaded reference loop (reference::euler_stage).
//
// The stage benchmarked is solve()'s RK1 stage: out = in + dt F(in), with the step's change
// max |out - in| (in = base = old). Counters: `points` (per stage), `points/s` (point updates
// per second of wall time) and `s/point` (its inverse). The reference runs on a smaller grid of
// the same rank, same last axis (named in the benchmark); it also reports `max_diff`, the
// largest |reference - fast kernel| on that grid, a check that both compute the same stage.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_systems.hpp"
#include "hjzones/aligned_array.hpp"
#include "hjzones/detail/stage_kernel.hpp"
#include "hjzones/grid.hpp"
#include "hjzones/reference_solver.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/systems/dubins_car.hpp"

namespace {

using namespace hjzones;
using T = float;
constexpr double pi = std::numbers::pi;
constexpr double cfl = 0.75;

// A grid, its system, a smooth signed-distance-like input and an output array.
template <class Sys, int N>
struct Problem {
  Grid<N> grid;
  Sys sys;
  AxisTables<T, N> tab;
  std::array<T, N> alpha{};
  T dt = 0;
  AlignedArray<T> in, out;

  Problem(const std::array<Axis, N>& axes, const Sys& s,
          const std::function<double(const std::array<double, N>&)>& level)
      : grid(axes), sys(s), tab(grid), in(grid.size()), out(grid.size(), T(0)) {
    const auto [rate, a] = dissipation_bounds(grid, sys, tab, Dissipation::GlobalLF, 1);
    alpha = a;
    dt = T(cfl / rate);
    for (std::int64_t f = 0; f < grid.size(); ++f) {
      const auto idx = grid.multi_index(f);
      std::array<double, N> x;
      for (int k = 0; k < N; ++k) x[k] = grid.coordinate(k, idx[k]);
      in[f] = T(level(x));
    }
  }
};

// Grids. Non-periodic positions and speeds, periodic headings; the last axis is contiguous.
std::array<Axis, 3> dubins_axes(int nxy, int ntheta) {
  return {Axis{"x", "m", -4, 4, nxy, false}, Axis{"y", "m", -4, 4, nxy, false},
          Axis{"theta", "rad", -pi, pi, ntheta, true}};
}
std::array<Axis, 5> axes5(int nx, int ny, int npsi, int nve, int nvc) {
  return {Axis{"x_R", "m", -30, 30, nx, false}, Axis{"y_R", "m", -20, 20, ny, false},
          Axis{"psi_C", "rad", -pi, pi, npsi, true}, Axis{"v_E", "m/s", 0, 30, nve, false},
          Axis{"v_C", "m/s", 0, 30, nvc, false}};
}
std::array<Axis, 6> axes6(int nx, int ny, int npsi, int nve, int nvc) {
  return {Axis{"x_R", "m", -30, 30, nx, false},      Axis{"y_R", "m", -20, 20, ny, false},
          Axis{"psi_E", "rad", -pi, pi, npsi, true}, Axis{"psi_C", "rad", -pi, pi, npsi, true},
          Axis{"v_E", "m/s", 0, 30, nve, false},     Axis{"v_C", "m/s", 0, 30, nvc, false}};
}

// Inputs: distances to a disc (3D: centred off the origin by the heading), plus terms in the
// headings and speeds, so that every axis sees varying derivatives (ENO/WENO choices matter).
double level3(const std::array<double, 3>& x) {
  return std::hypot(x[0] - 0.3 * std::cos(x[2]), x[1] - 0.3 * std::sin(x[2])) - 1.0;
}
double level5(const std::array<double, 5>& x) {
  return std::hypot(x[0], x[1]) - 5.0 + 0.5 * std::cos(x[2]) + 0.05 * (x[4] - x[3]);
}
double level6(const std::array<double, 6>& x) {
  return std::hypot(x[0], x[1]) - 5.0 + 0.5 * std::cos(x[3] - x[2]) + 0.05 * (x[5] - x[4]);
}

template <std::size_t N>
std::string shape_of(const std::array<Axis, N>& axes) {
  std::string s;
  for (std::size_t k = 0; k < N; ++k) s += (k ? "x" : "") + std::to_string(axes[k].points);
  return s;
}

// The benchmark grids (~2.7 M, ~7.9 M and ~16.7 M points) and the reference loop's smaller ones.
const std::array<Axis, 3> big3_axes = dubins_axes(129, 160), small3_axes = dubins_axes(65, 160);
const std::array<Axis, 5> big5_axes = axes5(41, 41, 21, 7, 32),
                          small5_axes = axes5(17, 17, 11, 7, 32);
const std::array<Axis, 6> big6_axes = axes6(21, 21, 13, 7, 32), small6_axes = axes6(9, 9, 7, 5, 32);

using P3 = Problem<systems::DubinsCar, 3>;
using P5 = Problem<bench_systems::TurnJoint5D, 5>;
using P6 = Problem<bench_systems::TurnJoint6D, 6>;

// Built on first use (outside the timed loop) and shared by all benchmarks of one grid.
P3& big3() {
  static P3 p(big3_axes, {}, level3);
  return p;
}
P3& small3() {
  static P3 p(small3_axes, {}, level3);
  return p;
}
P5& big5() {
  static P5 p(big5_axes, {}, level5);
  return p;
}
P5& small5() {
  static P5 p(small5_axes, {}, level5);
  return p;
}
P6& big6() {
  static P6 p(big6_axes, {}, level6);
  return p;
}
P6& small6() {
  static P6 p(small6_axes, {}, level6);
  return p;
}

void set_counters(benchmark::State& state, std::int64_t points) {
  const double pts = double(points);
  state.counters["points"] = pts;
  state.counters["points/s"] =
      benchmark::Counter(pts * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["s/point"] = benchmark::Counter(
      pts, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <class S, class Sys, int N>
using Kernel = detail::StageKernel<S, Dissipation::GlobalLF, Sys, T, N>;

// solve()'s RK1 stage into p.out; returns the step's change.
template <class S, class Sys, int N>
T fast_stage(Problem<Sys, N>& p, int threads) {
  const Kernel<S, Sys, N> kernel(p.grid, p.sys, p.tab, p.alpha, ReachMode::Set,
                                 Boundary::Extrapolate, false);
  return kernel.run(p.in.data(), p.in.data(), p.out.data(), p.in.data(), {0, 1, p.dt}, threads);
}

template <class S, class Sys, int N>
void bm_stage(benchmark::State& state, Problem<Sys, N>& (*get)(), int threads) {
  Problem<Sys, N>& p = get();
  const Kernel<S, Sys, N> kernel(p.grid, p.sys, p.tab, p.alpha, ReachMode::Set,
                                 Boundary::Extrapolate, false);
  for (auto _ : state) {
    T change =
        kernel.run(p.in.data(), p.in.data(), p.out.data(), p.in.data(), {0, 1, p.dt}, threads);
    benchmark::DoNotOptimize(change);
    benchmark::ClobberMemory();
  }
  set_counters(state, p.grid.size());
}

template <class S, class Sys, int N>
void bm_reference(benchmark::State& state, Problem<Sys, N>& (*get)()) {
  Problem<Sys, N>& p = get();
  const std::span<const T> u = std::as_const(p.in).span();
  std::vector<T> ref;
  for (auto _ : state) {
    ref =
        reference::euler_stage<Sys, T, N>(p.grid, p.sys, S::id, Dissipation::GlobalLF,
                                          Boundary::Extrapolate, ReachMode::Set, p.alpha, u, p.dt);
    benchmark::DoNotOptimize(ref.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, p.grid.size());
  fast_stage<S>(p, 1);
  double diff = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
    diff = std::max(diff, double(std::abs(ref[i] - p.out[i])));
  state.counters["max_diff"] = diff;
}

template <class S, class Sys, int N>
void register_scheme(const std::string& label, Problem<Sys, N>& (*big)(),
                     Problem<Sys, N>& (*small)(), const std::string& big_shape,
                     const std::string& small_shape) {
  const std::string scheme(S::name);
  for (const int threads : {1, 2})
    benchmark::RegisterBenchmark(
        ("stage/" + label + "/" + big_shape + "/" + scheme + "/threads:" + std::to_string(threads))
            .c_str(),
        bm_stage<S, Sys, N>, big, threads)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond)
        ->MinTime(0.5);
  // The fast kernel on the reference's grid too: the same-grid speed-up, and a grid whose two
  // arrays fit in the last-level cache (2.5-2.9 MB each), against the big grid's memory traffic.
  benchmark::RegisterBenchmark(
      ("stage/" + label + "/" + small_shape + "/" + scheme + "/threads:1").c_str(),
      bm_stage<S, Sys, N>, small, 1)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond)
      ->MinTime(0.5);
  benchmark::RegisterBenchmark(
      ("reference/" + label + "/" + small_shape + "/" + scheme + "/threads:1").c_str(),
      bm_reference<S, Sys, N>, small)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond)
      ->MinTime(0.5);
}

template <class Sys, int N>
void register_grid(const std::string& label, Problem<Sys, N>& (*big)(), Problem<Sys, N>& (*small)(),
                   const std::string& big_shape, const std::string& small_shape) {
  Schemes::for_each(
      [&]<class S>() { register_scheme<S, Sys, N>(label, big, small, big_shape, small_shape); });
}

}  // namespace

int main(int argc, char** argv) {
  // Registering builds no grid: a --benchmark_filter that skips a grid never allocates it.
  register_grid<systems::DubinsCar, 3>("3D_dubins", big3, small3, shape_of(big3_axes),
                                       shape_of(small3_axes));
  register_grid<bench_systems::TurnJoint5D, 5>("5D_turn", big5, small5, shape_of(big5_axes),
                                               shape_of(small5_axes));
  register_grid<bench_systems::TurnJoint6D, 6>("6D_turn", big6, small6, shape_of(big6_axes),
                                               shape_of(small6_axes));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
