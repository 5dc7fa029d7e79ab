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

}  // namespace hjzones::test_fixtures
