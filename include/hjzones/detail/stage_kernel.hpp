// One Runge-Kutta stage, line by line along the contiguous axis:
//   out = c0 * base + c1 * (in + dt * F(in)),
// F the numerical Hamiltonian of V_s = +H(x, grad V) in time-to-go s: Lax-Friedrichs,
//   F = H(x, (Dm + Dp) / 2) + sum_i alpha_i (Dp_i - Dm_i) / 2
// (hence the plus sign on the dissipation; docs/numerics.md), or for a separable system the
// per-axis Godunov flux F = sum_i F_i(Dm_i, Dp_i) (godunov.hpp); clamped to min(F, 0) for a tube.
// Every grid line needs only its own 2g + 1 neighbour lines per axis; ghost values beyond
// non-periodic boundaries are computed for the line being processed (never for the whole array).
// Scratch per thread: (2 N + 2 g (N - 1) + 3) lines + 2 g values. An optional time-varying target g
// and state constraint c are imposed in the same pass: out = max(min(out, g), c). With `bounded`,
// the Euler part in + dt F(in) is held within [lo, hi], the smallest and largest of `in` at the
// node and its 2 N axis neighbours (boundary values included): the discrete maximum principle that
// the first-order upwind scheme satisfies by itself (its update is a convex combination of those
// values under the CFL step), imposed on the higher-order schemes, whose ENO/WENO reconstructions
// otherwise overshoot. The exact solution keeps it too: under the CFL step the upwind point x + f
// ds moves at most one spacing in the sum over axes of |dx_k| / h_k, where a linear function
// changes by no more than along one axis. The bounds are taken in the Runge-Kutta combination's
// loop, from the 2 N neighbour lines while they are still in L1 (a pass per axis, loading and
// storing two lines of bounds, took 12 % of the 7D ENO2 stage).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <omp.h>

#include "hjzones/axis_tables.hpp"
#include "hjzones/boundary.hpp"
#include "hjzones/detail/line_box.hpp"
#include "hjzones/detail/whole_vectors.hpp"
#include "hjzones/godunov.hpp"
#include "hjzones/grid.hpp"
#include "hjzones/line_function.hpp"
#include "hjzones/schemes.hpp"
#include "hjzones/system.hpp"

namespace hjzones::detail {

// Visits every grid line (all axes but the last fixed) as (line number, indices of axes 0..N-2).
template <int N, class F>
inline void for_line_indices(const Grid<N>& grid, std::int64_t line, F&& f) {
  std::array<int, N> idx{};
  std::int64_t rest = line;
  for (int k = N - 2; k >= 0; --k) {
    idx[k] = static_cast<int>(rest % grid.points(k));
    rest /= grid.points(k);
  }
  f(idx);
}

// Calls f(line, indices of axes 0..N-2) for every grid line, lines shared among `threads`
// OpenMP threads with a static schedule (for passes outside the stage kernel).
template <int N, class F>
void for_each_line(const Grid<N>& grid, int threads, F&& f) {
  const std::int64_t lines = grid.size() / grid.points(N - 1);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t line = 0; line < lines; ++line)
    for_line_indices(grid, line, [&](const std::array<int, N>& idx) { f(line, idx); });
}

template <class T>
struct StageCoefficients {
  T c0 = 0, c1 = 1, dt = 0;
};

// Where the stencil value j (0..2g) of node i of an axis comes from (boundary_source of node
// i + j - g, relative to i), precomputed per axis so that a line needs no modulo: the node
// i + offset if dist == 0, else the ghost dist nodes beyond the edge node i + offset, whose inner
// neighbour is i + inner.
struct StencilSource {
  int offset = 0, inner = 0, dist = 0;
};

inline std::vector<StencilSource> stencil_sources(const Axis& axis, int g, Boundary b) {
  const int nk = axis.points, w = 2 * g + 1;
  std::vector<StencilSource> out(std::size_t(nk) * w);
  for (int i = 0; i < nk; ++i)
    for (int j = 0; j < w; ++j) {
      const BoundarySource s = boundary_source(axis, i + j - g, b);
      out[std::size_t(i) * w + j] = {s.node - i, s.inner - i, s.dist};
    }
  return out;
}

// Scheme: a struct of the Schemes list (schemes.hpp). The reach mode is a value, not a template
// parameter: the tube's min(H, 0) is min(H, cap) with cap = 0, the set's cap = +infinity leaves H
// (NaN included) as it is, so one kernel serves both at the cost of one min per node, and each
// (system, scheme, flux) is compiled once instead of twice.
template <class Scheme, Dissipation D, class Sys, class T, int N>
class StageKernel {
  static constexpr int g = Scheme::ghost_width;
  static constexpr int w = 2 * g + 1;

 public:
  // `lines`: the grid lines this kernel updates and how its arrays store them (a slab's,
  // slab.hpp; by default every line of arrays that hold the whole grid).
  StageKernel(const Grid<N>& grid, const Sys& sys, const AxisTables<T, N>& tables,
              const std::array<T, N>& alpha, ReachMode mode, Boundary boundary, bool bounded,
              std::optional<LineBox<N>> lines = std::nullopt)
      : grid_(grid),
        sys_(sys),
        tab_(tables),
        alpha_(alpha),
        cap_(mode == ReachMode::Tube ? T(0) : std::numeric_limits<T>::infinity()),
        n_(grid.points(N - 1)),
        bounded_(bounded),
        box_(lines ? *lines : LineBox<N>::whole(grid)) {
    for (int k = 0; k < N; ++k) inv_h_[k] = T(1.0 / grid.spacing(k));
    for (int k = 0; k + 1 < N; ++k) {
      sources_[k] = stencil_sources(grid.axis(k), g, boundary);
      prefetch_[k] = box_.stride[k] * std::int64_t(sizeof(T)) >= prefetch_stride_bytes;
    }
    for (int m = 1; m <= g; ++m) {
      ghost_sources_[2 * (m - 1)] = boundary_source(grid.axis(N - 1), -m, boundary);
      ghost_sources_[2 * (m - 1) + 1] = boundary_source(grid.axis(N - 1), n_ - 1 + m, boundary);
    }
  }

  // Returns max |out - old| over the kernel's lines if `old` is given (the step's change; infinite
  // if a value of `out` is not finite), else 0. With `target`, out = min(out, g); with
  // `constraint`, then out = max(out, c) (the change includes both).
  T run(const T* in, const T* base, T* out, const T* old, StageCoefficients<T> c, int threads,
        const LineFunction<T>* target = nullptr,
        const LineFunction<T>* constraint = nullptr) const {
    return run_lines(box_, in, base, out, old, c, threads, target, constraint);
  }
  const LineBox<N>& box() const { return box_; }

  // run() on the lines of `part`, a part of the kernel's box (box().cut(..)), only (the same
  // values there). `poll`, if given, is called every 64 lines by the team's first thread, the one
  // that called run_lines (MPI_THREAD_FUNNELED: a ghost exchange in flight progresses meanwhile).
  T run_lines(const LineBox<N>& part, const T* in, const T* base, T* out, const T* old,
              StageCoefficients<T> c, int threads, const LineFunction<T>* target,
              const LineFunction<T>* constraint,
              const std::function<void()>* poll = nullptr) const {
    const std::int64_t lines = part.lines();
    T change = 0;
    if (lines <= 0) return change;
#pragma omp parallel num_threads(threads) reduction(max : change)
    {
      std::vector<T> scratch(static_cast<std::size_t>(n_) * (2 * N + 2 * g * (N - 1) + 3) + 2 * g);
      // OpenMP's static schedule by hand: one contiguous block of lines per thread, whose line
      // indices advance like an odometer (no division per line).
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      const std::int64_t first = lines * t / nt, last = lines * (t + 1) / nt;
      const std::function<void()>* my_poll = t == 0 ? poll : nullptr;
      std::array<int, N> idx = first < last ? part.indices(first) : std::array<int, N>{};
      for (std::int64_t line = first; line < last; ++line) {
        if (my_poll && (line - first) % 64 == 0) (*my_poll)();
        change = std::max(
            change, process_line(idx, in, base, out, old, c, target, constraint, scratch.data()));
        part.advance(idx);
      }
    }
    return change;
  }

 private:
  T process_line(const std::array<int, N>& idx, const T* in, const T* base, T* out, const T* old,
                 StageCoefficients<T> c, const LineFunction<T>* target,
                 const LineFunction<T>* constraint, T* scratch) const {
    const int n = n_;
    T* dm = scratch;                  // dm[k * n + i]
    T* dp = scratch + N * n;          // dp[k * n + i]
    T* ghosts = scratch + 2 * N * n;  // up to 2g ghost lines per slow axis, kept for the bounds
    T* ext = ghosts + 2 * g * (N - 1) * n;  // the contiguous line with g ghosts at each end
    const std::int64_t off = box_.offset(idx);
    const T* u = in + off;
    Point<T, N> pt{};
    const T* lines[w];
    // The lines one node below and above along each axis (ghosts included): the bounded clamp's.
    std::array<const T*, N> below, above;
    for (int k = 0; k + 1 < N; ++k) {
      tab_.fill(pt, k, idx[k]);
      const std::int64_t sk = box_.stride[k];
      const StencilSource* src = sources_[k].data() + std::size_t(idx[k]) * w;
      int used_ghosts = 0;
      for (int j = 0; j < w; ++j) {
        const T* e = in + off + src[j].offset * sk;
        if (prefetch_[k]) prefetch_next_line(e);
        if (src[j].dist == 0) {
          lines[j] = e;
        } else {
          const T* q = in + off + src[j].inner * sk;
          T* gl = ghosts + (2 * g * k + used_ghosts++) * n;
          for (int i = 0; i < n; ++i) gl[i] = extrapolate_away_from_zero(e[i], q[i], src[j].dist);
          lines[j] = gl;
        }
      }
      Scheme::derivatives_on_line(lines, n, inv_h_[k], dm + k * n, dp + k * n);
      below[k] = lines[g - 1], above[k] = lines[g + 1];
    }

    // Contiguous axis: copy the line once into `ext` with its ghost values.
    std::copy_n(u, n, ext + g);
    auto at = [u](int j) { return u[j]; };
    for (int m = 1; m <= g; ++m) {
      ext[g - m] = boundary_value<T>(ghost_sources_[2 * (m - 1)], at);
      ext[g + n - 1 + m] = boundary_value<T>(ghost_sources_[2 * (m - 1) + 1], at);
    }
    for (int j = 0; j < w; ++j) lines[j] = ext + j;
    Scheme::derivatives_on_line(lines, n, inv_h_[N - 1], dm + (N - 1) * n, dp + (N - 1) * n);
    below[N - 1] = ext + g - 1, above[N - 1] = ext + g + 1;

    // The Hamiltonian and dissipation for the whole line, in a branch-free loop the compiler
    // vectorises (the per-point Point is a copy, so iterations are independent), in whole
    // vectors (r is no input).
    T* r = ext + n + 2 * g;
    const T *tx = tab_.x[N - 1].data(), *ts = tab_.sin[N - 1].data(), *tc = tab_.cos[N - 1].data();
    for_each_point_in_whole_vectors(
        n, [&](int i) __attribute__((always_inline)) {
          Point<T, N> q;
#pragma GCC unroll 8
          for (int k = 0; k + 1 < N; ++k)
            q.x[k] = pt.x[k], q.sin[k] = pt.sin[k], q.cos[k] = pt.cos[k];
          q.x[N - 1] = tx[i];
          q.sin[N - 1] = ts[i];
          q.cos[N - 1] = tc[i];
          T rhs = 0;
          if constexpr (D == Dissipation::Godunov) {
            const std::array<RateRange<T>, N> rate = sys_.template rate_ranges<T>(q);
            [&]<int... K>(std::integer_sequence<int, K...>) {
              ((rhs += axis_flux<Sys, K>(rate[K], dm[K * n + i], dp[K * n + i])), ...);
            }
            (std::make_integer_sequence<int, N>{});
          } else {
            std::array<T, N> p;
#pragma GCC unroll 8
            for (int k = 0; k < N; ++k) p[k] = T(0.5) * (dm[k * n + i] + dp[k * n + i]);
            rhs = sys_.template hamiltonian<T>(q, p);
          }
          if constexpr (D == Dissipation::GlobalLF) {
#pragma GCC unroll 8
            for (int k = 0; k < N; ++k) rhs += alpha_[k] * T(0.5) * (dp[k * n + i] - dm[k * n + i]);
          } else if constexpr (D == Dissipation::LocalLF) {
            const std::array<T, N> a = sys_.template partial_bounds<T>(q);
#pragma GCC unroll 8
            for (int k = 0; k < N; ++k) rhs += a[k] * T(0.5) * (dp[k * n + i] - dm[k * n + i]);
          }
          r[i] = std::min(rhs, cap_);
        });
    // The Runge-Kutta combination, in r; `out` may be `base` or `old` (in place), never `in`,
    // so it is written last.
    const T* b = base + off;
    if (bounded_) {
      // The bounds over the axes in order 0..N-1, each min(lo, min(below, above)) (the order fixes
      // which zero's sign a tie keeps). The clamp as selects on values: std::clamp's references
      // become a load through a selected pointer, which GCC does not vectorise. The same result
      // as std::clamp, NaN included (it passes through).
#pragma omp simd
      for (int i = 0; i < n; ++i) {
        T l = u[i], h = u[i];
#pragma GCC unroll 8
        for (int k = 0; k < N; ++k) {
          const T a = below[k][i], z = above[k][i];
          l = std::min(l, std::min(a, z));
          h = std::max(h, std::max(a, z));
        }
        const T x = u[i] + c.dt * r[i];
        const T clamped = x < l ? l : (h < x ? h : x);
        r[i] = c.c0 * b[i] + c.c1 * clamped;
      }
    } else {
#pragma omp simd
      for (int i = 0; i < n; ++i) r[i] = c.c0 * b[i] + c.c1 * (u[i] + c.dt * r[i]);
    }
    if (target) {
      T* gl = r + n;
      (*target)(std::span<const int>(idx.data(), N - 1), std::span<T>(gl, n));
#pragma omp simd
      for (int i = 0; i < n; ++i) r[i] = std::min(r[i], gl[i]);
    }
    if (constraint) {
      T* cl = r + n;
      (*constraint)(std::span<const int>(idx.data(), N - 1), std::span<T>(cl, n));
#pragma omp simd
      for (int i = 0; i < n; ++i) r[i] = std::max(r[i], cl[i]);
    }
    T change = 0;
    if (old) {
      const T* prev = old + off;
      // A non-finite new value (prev is finite) counts as an infinite change: NaN fails <=.
      constexpr T big = std::numeric_limits<T>::max(), inf = std::numeric_limits<T>::infinity();
#pragma omp simd reduction(max : change)
      for (int i = 0; i < n; ++i) {
        const T d = std::abs(r[i] - prev[i]);
        change = std::max(change, d <= big ? d : inf);
      }
    }
    std::copy_n(r, n, out + off);
    return change;
  }

  // Asks for the line that follows `line` in memory, the same stencil line of the next grid line
  // (the next one this thread processes but at a box's edge), to be on its way to the cache. The
  // address is arithmetic only: past the array's end it is never read, and a prefetch never
  // faults.
  void prefetch_next_line(const T* line) const {
    const std::uintptr_t next =
        reinterpret_cast<std::uintptr_t>(line) + std::uintptr_t(n_) * sizeof(T);
    for (std::uintptr_t b = 0; b < std::uintptr_t(n_) * sizeof(T); b += 64)
      __builtin_prefetch(reinterpret_cast<const void*>(next + b));
  }

  const Grid<N>& grid_;
  const Sys& sys_;
  const AxisTables<T, N>& tab_;
  std::array<T, N> alpha_;
  T cap_;  // the Hamiltonian's upper bound: 0 for a tube, +infinity for a set
  std::array<T, N> inv_h_{};
  int n_;
  bool bounded_;
  LineBox<N> box_;
  std::array<std::vector<StencilSource>, N> sources_;  // axes 0..N-2
  // Axes 0..N-2 whose stencil lines are prefetched a line ahead: those of a stride of 128 KiB or
  // more. Their 2 g + 1 lines each are as many streams from L3 or memory (their reuse spans more
  // than an L2), more than the hardware prefetcher follows: the ENO2 stage of the full lane change
  // (strides 160 KiB, 1.7 and 39 MiB) waited on their loads for half its time without it.
  static constexpr std::int64_t prefetch_stride_bytes = 128 * 1024;
  std::array<bool, N> prefetch_{};
  // The contiguous axis' ghosts m = 1..g: [2 (m - 1)] below node 0, [2 (m - 1) + 1] above n - 1.
  std::array<BoundarySource, 2 * g> ghost_sources_;
};

}  // namespace hjzones::detail
