// Per-axis coordinate, sin and cos tables of a grid in a solve's scalar type, from which a
// solve fills each Point (so a Hamiltonian never calls a trigonometric function). Built once
// per solve; dissipation_bounds and the stage kernel read them.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "hjzones/grid.hpp"
#include "hjzones/system.hpp"

namespace hjzones {

template <class T, int N>
struct AxisTables {
  std::array<std::vector<T>, N> x, sin, cos;
  explicit AxisTables(const Grid<N>& grid) {
    for (int k = 0; k < N; ++k)
      for (int i = 0; i < grid.points(k); ++i) {
        const double c = grid.coordinate(k, i);
        x[k].push_back(T(c));
        sin[k].push_back(T(std::sin(c)));
        cos[k].push_back(T(std::cos(c)));
      }
  }
  // Sets axis k of p to node i.
  void fill(Point<T, N>& p, int k, int i) const {
    p.x[k] = x[k][i];
    p.sin[k] = sin[k][i];
    p.cos[k] = cos[k][i];
  }
};

}  // namespace hjzones
