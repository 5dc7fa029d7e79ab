#include "hjzones/grid.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace hjzones {

double Axis::spacing() const {
  return periodic ? (upper - lower) / points : (upper - lower) / (points - 1);
}

void Axis::validate(const std::string& context) const {
  const std::string where = fmt::format("{}: axis '{}'", context, name);
  if (name.empty()) throw std::invalid_argument(context + ": axis name must not be empty");
  if (!std::isfinite(lower) || !std::isfinite(upper))
    throw std::invalid_argument(where + ": lower and upper must be finite");
  if (!(upper > lower))
    throw std::invalid_argument(
        fmt::format("{}: upper ({}) must be greater than lower ({})", where, upper, lower));
  if (points < 3)
    throw std::invalid_argument(fmt::format("{}: points ({}) must be >= 3", where, points));
}

template <int N>
Grid<N>::Grid(const std::array<Axis, N>& axes) : axes_(axes) {
  std::int64_t s = 1;
  for (int k = N - 1; k >= 0; --k) {
    axes_[k].validate("grid");
    spacing_[k] = axes_[k].spacing();
    stride_[k] = s;
    if (s > std::numeric_limits<std::int64_t>::max() / axes_[k].points)
      throw std::invalid_argument("grid: point count overflows 64 bits");
    s *= axes_[k].points;
  }
  size_ = s;
}

namespace {
template <int N>
std::array<Axis, N> to_array(const std::vector<Axis>& axes) {
  if (axes.size() != static_cast<std::size_t>(N))
    throw std::invalid_argument(fmt::format("grid: expected {} axes, got {}", N, axes.size()));
  std::array<Axis, N> a;
  for (int k = 0; k < N; ++k) a[k] = axes[k];
  return a;
}
}  // namespace

template <int N>
Grid<N>::Grid(const std::vector<Axis>& axes) : Grid(to_array<N>(axes)) {}

template <int N>
double Grid<N>::cell_volume() const {
  double v = 1.0;
  for (double h : spacing_) v *= h;
  return v;
}

template class Grid<1>;
template class Grid<2>;
template class Grid<3>;
template class Grid<4>;
template class Grid<5>;
template class Grid<6>;
template class Grid<7>;

std::int64_t point_count(const std::vector<Axis>& axes) {
  std::int64_t n = 1;
  for (const Axis& a : axes) {
    if (a.points <= 0 || n > std::numeric_limits<std::int64_t>::max() / a.points)
      throw std::invalid_argument(
          fmt::format("grid: the point count overflows 64 bits at axis '{}'", a.name));
    n *= a.points;
  }
  return n;
}

std::vector<std::int64_t> row_major_strides(const std::vector<Axis>& axes) {
  std::vector<std::int64_t> s(axes.size(), 1);
  for (int k = int(axes.size()) - 2; k >= 0; --k) s[k] = s[k + 1] * axes[k + 1].points;
  return s;
}

GridBlock GridBlock::whole(const std::vector<Axis>& axes) {
  GridBlock b;
  for (const Axis& a : axes) b.begin.push_back(0), b.end.push_back(a.points);
  return b;
}

GridBlock GridBlock::planes(const std::vector<Axis>& axes, int axis, int first, int last) {
  GridBlock b = whole(axes);
  if (axis >= 0 && axis < int(axes.size()))
    b.begin[std::size_t(axis)] = first, b.end[std::size_t(axis)] = last;
  return b;
}

bool GridBlock::is_whole(const std::vector<Axis>& axes) const {
  return *this == whole(axes);
}

std::int64_t GridBlock::points(const std::vector<Axis>& axes) const {
  std::int64_t n = 1;
  for (std::size_t k = 0; k < axes.size() && k < begin.size() && k < end.size(); ++k)
    n *= end[k] - begin[k];
  return n;
}

std::vector<Axis> GridBlock::extents(const std::vector<Axis>& axes) const {
  std::vector<Axis> out = axes;
  for (std::size_t k = 0; k < out.size(); ++k) out[k].points = end[k] - begin[k];
  return out;
}

void GridBlock::validate(const std::vector<Axis>& axes, const std::string& context) const {
  if (begin.size() != axes.size() || end.size() != axes.size())
    throw std::invalid_argument(fmt::format("{}: a block of {} ranges on a grid of rank {}",
                                            context, begin.size(), axes.size()));
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const int n = axes[k].points;
    if (!(begin[k] >= 0 && begin[k] < end[k] && end[k] <= n))
      throw std::invalid_argument(
          fmt::format("{}: block nodes [{}, {}) of axis '{}' are not within [0, {}) or empty",
                      context, begin[k], end[k], axes[k].name, n));
  }
}

void validate_axes(const std::vector<Axis>& axes, const std::string& context) {
  if (axes.empty() || axes.size() > 7)
    throw std::invalid_argument(fmt::format("{}: rank {} is outside 1..7", context, axes.size()));
  for (std::size_t k = 0; k < axes.size(); ++k) {
    axes[k].validate(context);
    for (std::size_t j = 0; j < k; ++j)
      if (axes[j].name == axes[k].name)
        throw std::invalid_argument(fmt::format(
            "{}: axis name '{}' is used twice; axis names must be unique", context, axes[k].name));
  }
}

bool same_nodes(const std::vector<Axis>& a, const std::vector<Axis>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].name != b[k].name || a[k].points != b[k].points || a[k].lower != b[k].lower ||
        a[k].upper != b[k].upper || a[k].periodic != b[k].periodic)
      return false;
  return true;
}

}  // namespace hjzones
