// A function's values at a grid's nodes, row-major (grid.hpp): the solver tests' initial values.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "hjzones/grid.hpp"

namespace hjzones::test_fixtures {

// v[flat index of node x] = T(f(x)), x the node's coordinates.
template <class T, int N, class F>
std::vector<T> sample(const Grid<N>& grid, F&& f) {
  std::vector<T> v(grid.size());
  for (std::int64_t i = 0; i < grid.size(); ++i) {
    const auto idx = grid.multi_index(i);
    std::array<double, N> x;
    for (int k = 0; k < N; ++k) x[k] = grid.coordinate(k, idx[k]);
    v[i] = T(f(x));
  }
  return v;
}

// The block's planes of a whole grid's dataset (row-major on `axes`): what one rank holds.
template <class T>
std::vector<T> planes_of(const std::vector<T>& all, const std::vector<Axis>& axes,
                         const GridBlock& b) {
  std::int64_t outer = 1, inner = 1;
  for (int k = 0; k < int(axes.size()); ++k)
    if (k != b.axis) (k < b.axis ? outer : inner) *= axes[std::size_t(k)].points;
  const std::int64_t n = axes[std::size_t(b.axis)].points;
  std::vector<T> out;
  for (std::int64_t o = 0; o < outer; ++o)
    out.insert(out.end(), all.begin() + (o * n + b.begin) * inner,
               all.begin() + (o * n + b.end) * inner);
  return out;
}

}  // namespace hjzones::test_fixtures
