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

// The block's nodes of a whole grid's dataset (row-major on `axes`), row-major over the block:
// what one rank holds. Node by node, the definition of GridBlock's layout.
template <class T>
std::vector<T> block_of(const std::vector<T>& all, const std::vector<Axis>& axes,
                        const GridBlock& b) {
  const std::vector<std::int64_t> stride = row_major_strides(axes);
  std::vector<T> out;
  std::vector<int> idx(b.begin);
  for (std::int64_t f = 0; f < b.points(axes); ++f) {
    std::int64_t g = 0;
    for (std::size_t k = 0; k < axes.size(); ++k) g += idx[k] * stride[k];
    out.push_back(all[std::size_t(g)]);
    for (std::size_t k = axes.size(); k-- > 0 && ++idx[k] == b.end[k];) idx[k] = b.begin[k];
  }
  return out;
}

}  // namespace hjzones::test_fixtures
