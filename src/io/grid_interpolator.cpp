#include "hjzones/grid_interpolator.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/solver_options.hpp"

namespace hjzones {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// The 2^N corners, reduced one axis at a time: up[k] is the flat offset from the lower to the
// upper node on axis k (negative where a periodic axis wraps), w[k] the upper node's weight.
template <int N>
double corners(const float* v, const std::int64_t* up, const double* w) {
  if constexpr (N == 0) {
    return double(*v);
  } else {
    const double a = corners<N - 1>(v, up + 1, w + 1);
    const double b = corners<N - 1>(v + up[0], up + 1, w + 1);
    return a + w[0] * (b - a);
  }
}

// On the grid along axis a at t = (z - lower) / h: within max_periodic_wraps periods on a periodic
// axis, within the reference interpolation's relative tolerance of [0, points - 1]
// (interpolate.hpp) elsewhere; never a NaN (the comparisons fail for it).
template <class AxisLookup>
bool on_axis(const AxisLookup& a, double t) {
  return a.periodic ? std::abs(t) <= max_periodic_wraps * a.points
                    : t >= -1e-9 && t <= a.last + 1e-9;
}
}  // namespace

template <int N>
bool GridInterpolator::locate(const AxisLookup* axes, const double* state, std::int64_t& base,
                              std::int64_t* up, double* w) {
  base = 0;
  for (int k = 0; k < N; ++k) {
    const AxisLookup& a = axes[k];
    double t = (state[k] - a.lower) * a.inverse_spacing;
    if (!on_axis(a, t)) return false;
    int i = 0;
    if (a.periodic) {
      // The rounding of the wrap may leave t a hair outside [0, points].
      t = std::clamp(t - a.points * std::floor(t / a.points), 0.0, double(a.points));
      i = std::min(int(t), a.points - 1);
      up[k] = (i + 1 == a.points ? -i : 1) * a.stride;
    } else {
      t = std::clamp(t, 0.0, a.last);
      i = std::min(int(t), a.points - 2);
      up[k] = a.stride;
    }
    w[k] = t - i;
    base += i * a.stride;
  }
  return true;
}

template <int N>
double GridInterpolator::lookup_rank(const AxisLookup* axes, const float* data,
                                     const double* state) {
  std::int64_t base, up[N];
  double w[N];
  return locate<N>(axes, state, base, up, w) ? corners<N>(data + base, up, w) : nan;
}

// A large batch is answered in the order of its cells: the corners' reads then sweep the grid
// forward, neighbouring queries sharing pages and cache lines, instead of jumping over it at
// random (docs/benchmarks.md has the speed-up). The order is a counting sort into up to 2^16
// buckets of equal ranges of the lower corner's flat index (one pass, unlike a comparison sort; a
// bucket of the 7D grid spans 9 KB of each of the 64 corner streams), the states off the grid in a
// last bucket. Each thread orders its own share, in blocks of at most 2^22 states (bounded work
// arrays: 8 bytes a state). Every value is computed alone, so the order does not change it.
template <int N>
void GridInterpolator::batch_rank(const AxisLookup* axes, const float* data, const double* states,
                                  double* out, std::int64_t n, int threads) {
  constexpr std::int64_t block = std::int64_t(1) << 22, max_buckets = std::int64_t(1) << 16;
  constexpr std::int64_t sort_from = 4096;  // smaller batches: the order buys nothing
  // In cell order the states and answers are read and written at random: fetched `ahead`
  // queries early, they arrive while the corners are read (1.5-1.8x faster, docs/benchmarks.md).
  constexpr std::int64_t ahead = 8;
  if (n < sort_from) {
    for (std::int64_t i = 0; i < n; ++i) out[i] = lookup_rank<N>(axes, data, states + i * N);
    return;
  }
  const std::uint64_t points = std::uint64_t(axes[0].stride) * std::uint64_t(axes[0].points);
#pragma omp parallel num_threads(threads)
  {
    const std::int64_t t = omp_get_thread_num(), share = omp_get_num_threads();
    const std::int64_t first = n * t / share, last = n * (t + 1) / share;
    std::vector<std::uint32_t> bucket_of, order, start;
    for (std::int64_t b = first; b < last; b += block) {
      const std::int64_t count = std::min(block, last - b);
      const std::uint64_t buckets = std::uint64_t(std::min(max_buckets, count));  // + off grid
      bucket_of.resize(std::size_t(count));
      order.resize(std::size_t(count));
      start.assign(std::size_t(buckets + 2), 0);
      for (std::int64_t i = 0; i < count; ++i) {
        std::int64_t base, up[N];
        double w[N];
        const bool on = locate<N>(axes, states + (b + i) * N, base, up, w);
        const std::uint32_t k =
            std::uint32_t(on ? std::uint64_t(base) * buckets / points : buckets);
        bucket_of[std::size_t(i)] = k;
        ++start[k + 1];
      }
      for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
      for (std::int64_t i = 0; i < count; ++i)
        order[start[bucket_of[std::size_t(i)]]++] = std::uint32_t(i);
      for (std::int64_t j = 0; j < count; ++j) {
        if (j + ahead < count) {  // a state's 8 N bytes may straddle two lines
          const std::int64_t next = b + std::int64_t(order[std::size_t(j + ahead)]);
          __builtin_prefetch(states + next * N);
          __builtin_prefetch(states + next * N + N - 1);
          __builtin_prefetch(out + next, 1);
        }
        const std::int64_t i = b + std::int64_t(order[std::size_t(j)]);
        out[i] = lookup_rank<N>(axes, data, states + i * N);
      }
    }
  }
}

GridInterpolator::GridInterpolator(const std::vector<Axis>& axes, const std::string& context)
    : axes_(axes) {
  validate_axes(axes_, context);
  points_ = point_count(axes_);
  const std::vector<std::int64_t> stride = row_major_strides(axes_);
  for (std::size_t k = 0; k < axes_.size(); ++k)
    lookup_.push_back({axes_[k].lower, 1 / axes_[k].spacing(), double(axes_[k].points - 1),
                       stride[k], axes_[k].points, axes_[k].periodic});
}

// The one dispatch from the runtime rank to the compile-time kernels: f.operator()<N>().
template <class F>
decltype(auto) GridInterpolator::with_rank(F&& f) const {
  switch (lookup_.size()) {
    case 1:
      return f.template operator()<1>();
    case 2:
      return f.template operator()<2>();
    case 3:
      return f.template operator()<3>();
    case 4:
      return f.template operator()<4>();
    case 5:
      return f.template operator()<5>();
    case 6:
      return f.template operator()<6>();
    case 7:
      return f.template operator()<7>();
  }
  throw std::logic_error("interpolation: rank checked at construction");
}

double GridInterpolator::lookup(const float* data, const double* state) const {
  return with_rank([&]<int N>() { return lookup_rank<N>(lookup_.data(), data, state); });
}

namespace {
void check_state_size(std::size_t got, int rank, const char* what) {
  if (got != std::size_t(rank))
    throw std::invalid_argument(
        fmt::format("interpolation: {} {} coordinates for a grid of rank {}", what, got, rank));
}
}  // namespace

void GridInterpolator::check_values(std::span<const float> values) const {
  if (values.size() != std::size_t(points_))
    throw std::invalid_argument(
        fmt::format("interpolation: {} values for a grid of {} points", values.size(), points_));
}

int GridInterpolator::off_grid_axis(std::span<const double> state) const {
  check_state_size(state.size(), rank(), "a state of");
  for (std::size_t k = 0; k < lookup_.size(); ++k)
    if (!on_axis(lookup_[k], (state[k] - lookup_[k].lower) * lookup_[k].inverse_spacing))
      return int(k);
  return -1;
}

double GridInterpolator::value(std::span<const float> values, std::span<const double> state) const {
  check_state_size(state.size(), rank(), "a state of");
  check_values(values);
  return lookup(values.data(), state.data());
}

namespace {
[[noreturn]] void throw_off_grid(const Axis& a, double x) {
  throw std::out_of_range(fmt::format("axis '{}': coordinate {} is off the grid [{}, {}]{}", a.name,
                                      x, a.lower, a.upper, a.periodic ? " (periodic)" : ""));
}
}  // namespace

double GridInterpolator::value_on_grid(std::span<const float> values,
                                       std::span<const double> state) const {
  const int k = off_grid_axis(state);
  if (k >= 0) throw_off_grid(axes_[std::size_t(k)], state[std::size_t(k)]);
  return value(values, state);
}

void GridInterpolator::value(std::span<const float> values, std::span<const double> states,
                             std::span<double> out, int threads) const {
  const std::size_t d = std::size_t(rank());
  if (states.size() % d != 0 || states.size() / d != out.size())
    throw std::invalid_argument(
        fmt::format("interpolation: {} coordinates are not {} states of rank {}", states.size(),
                    out.size(), d));
  check_values(values);
  const int team = team_size(threads, "interpolation");
  with_rank([&]<int N>() {
    batch_rank<N>(lookup_.data(), values.data(), states.data(), out.data(),
                  std::int64_t(out.size()), team);
  });
}

Slice2D GridInterpolator::slice(std::span<const float> values, int ax, int ay,
                                const std::vector<double>& at) const {
  const int n = rank();
  if (ax < 0 || ay < 0 || ax >= n || ay >= n || ax == ay)
    throw std::invalid_argument(fmt::format(
        "slice: axes {} and {} are not two different axes of a grid of rank {}", ax, ay, n));
  check_state_size(at.size(), n, "a slice at");
  check_values(values);
  const Axis &x = axes_[std::size_t(ax)], &y = axes_[std::size_t(ay)];
  std::vector<double> state = at;
  state[std::size_t(ax)] = x.lower, state[std::size_t(ay)] = y.lower;
  if (const int k = off_grid_axis(state); k >= 0)
    throw_off_grid(axes_[std::size_t(k)], state[std::size_t(k)]);
  Slice2D s{x, y, x.points, y.points, {}};
  s.values.resize(std::size_t(s.nx) * std::size_t(s.ny));
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      state[std::size_t(ax)] = x.coordinate(i), state[std::size_t(ay)] = y.coordinate(j);
      s.values[std::size_t(j) * std::size_t(s.nx) + std::size_t(i)] =
          lookup(values.data(), state.data());
    }
  return s;
}

}  // namespace hjzones
