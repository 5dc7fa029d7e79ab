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

double interpolate(const std::vector<Axis>& axes, std::span<const float> values,
                   std::span<const double> x) {
  if (values.size() != std::size_t(point_count(axes)))
    throw std::invalid_argument(fmt::format("interpolate: {} values for a grid of {} points",
                                            values.size(), point_count(axes)));
  if (x.size() != axes.size())
    throw std::invalid_argument(
        fmt::format("interpolate: {} coordinates for a grid of rank {}", x.size(), axes.size()));
  const std::size_t n = axes.size();
  std::vector<AxisBracket> b(n);
  for (std::size_t k = 0; k < n; ++k) b[k] = bracket(axes[k], x[k]);
  const std::vector<std::int64_t> stride = row_major_strides(axes);
  // The sum over the 2^n corners: bit k of `mask` picks the upper node on axis k.
  double sum = 0;
  for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
    double w = 1;
    std::int64_t f = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const bool up = mask >> k & 1u;
      w *= up ? b[k].w : 1 - b[k].w;
      f += (up ? b[k].i1 : b[k].i0) * stride[k];
    }
    if (w != 0) sum += w * values[std::size_t(f)];
  }
  return sum;
}

}  // namespace hjzones
