#include "hjzones/interpolate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace hjzones {

AxisBracket bracket(const Axis& axis, double x) {
  if (!std::isfinite(x))
    throw std::out_of_range(fmt::format("axis '{}': coordinate {} is not finite", axis.name, x));
  const double h = axis.spacing();
  double t = (x - axis.lower) / h;
  const int n = axis.points;
  if (axis.periodic) {
    if (!(std::abs(t) <= max_periodic_wraps * n))
      throw std::out_of_range(
          fmt::format("axis '{}': coordinate {} is more than {} periods from [{}, {}]", axis.name,
                      x, max_periodic_wraps, axis.lower, axis.upper));
    t = std::fmod(t, double(n));
    if (t < 0) t += n;
    const int i0 = std::min(int(std::floor(t)), n - 1);
    return {i0, (i0 + 1) % n, t - i0};
  }
  if (!(x >= axis.lower - 1e-9 * h && x <= axis.upper + 1e-9 * h))
    throw std::out_of_range(fmt::format("axis '{}': coordinate {} is outside [{}, {}]", axis.name,
                                        x, axis.lower, axis.upper));
  t = std::clamp(t, 0.0, double(n - 1));
  const int i0 = std::min(int(std::floor(t)), n - 2);
  return {i0, i0 + 1, t - i0};
}

namespace {

// Sum over the 2^m corners of the brackets of the axes in `which`, from flat offset `base`.
double corners(std::span<const float> values, const std::vector<std::int64_t>& stride,
               const std::vector<int>& which, const std::vector<AxisBracket>& b,
               std::int64_t base) {
  double sum = 0;
  const std::size_t m = which.size();
  for (std::uint32_t mask = 0; mask < (1u << m); ++mask) {
    double w = 1;
    std::int64_t f = base;
    for (std::size_t j = 0; j < m; ++j) {
      const AxisBracket& a = b[which[j]];
      const bool up = mask >> j & 1u;
      w *= up ? a.w : 1 - a.w;
      f += (up ? a.i1 : a.i0) * stride[which[j]];
    }
    if (w != 0) sum += w * values[f];
  }
  return sum;
}

void check_size(const std::vector<Axis>& axes, std::span<const float> values) {
  if (values.size() != std::size_t(point_count(axes)))
    throw std::invalid_argument(fmt::format("interpolate: {} values for a grid of {} points",
                                            values.size(), point_count(axes)));
}

}  // namespace

double interpolate(const std::vector<Axis>& axes, std::span<const float> values,
                   std::span<const double> x) {
  check_size(axes, values);
  if (x.size() != axes.size())
    throw std::invalid_argument(
        fmt::format("interpolate: {} coordinates for a grid of rank {}", x.size(), axes.size()));
  std::vector<AxisBracket> b(axes.size());
  std::vector<int> all(axes.size());
  for (std::size_t k = 0; k < axes.size(); ++k) b[k] = bracket(axes[k], x[k]), all[k] = int(k);
  return corners(values, row_major_strides(axes), all, b, 0);
}

Slice2D extract_slice(const std::vector<Axis>& axes, std::span<const float> values, int ax, int ay,
                      const std::vector<double>& at) {
  check_size(axes, values);
  const int n = int(axes.size());
  if (ax < 0 || ay < 0 || ax >= n || ay >= n || ax == ay)
    throw std::invalid_argument("slice: need two different axes of the grid");
  if (at.size() != axes.size())
    throw std::invalid_argument(
        fmt::format("slice: {} fixed coordinates for rank {}", at.size(), n));
  const auto stride = row_major_strides(axes);
  std::vector<AxisBracket> b(n);
  std::vector<int> fixed;
  for (int k = 0; k < n; ++k)
    if (k != ax && k != ay) b[k] = bracket(axes[k], at[k]), fixed.push_back(k);
  Slice2D s{axes[ax], axes[ay], axes[ax].points, axes[ay].points, {}};
  s.values.resize(std::size_t(s.nx) * s.ny);
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i)
      s.values[std::size_t(j) * s.nx + i] =
          corners(values, stride, fixed, b, i * stride[ax] + j * stride[ay]);
  return s;
}

}  // namespace hjzones
