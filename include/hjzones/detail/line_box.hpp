// Which grid lines a pass visits and where an array stores them: a box of the slow axes' nodes,
// the layout of a slab's stored array (slab.hpp) or of the whole grid's.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "hjzones/grid.hpp"

namespace hjzones::detail {

// The grid lines of the nodes [lo_k, hi_k) of axes k = 0..N-2 (the contiguous axis whole) in an
// array that stores the nodes from stored_lo_k on with strides `stride` (a slab's, slab.hpp):
//   local index of node (i_0, .., i_{N-1}) = sum_k (i_k - stored_lo_k) stride_k,
// their lines numbered row-major over the box. By default (whole()) every line of an array that
// holds the grid.
template <int N>
struct LineBox {
  std::array<int, N> lo{}, hi{}, stored_lo{};
  std::array<std::int64_t, N> stride{};

  static LineBox whole(const Grid<N>& grid) {
    LineBox b;
    for (int k = 0; k < N; ++k) b.hi[k] = grid.points(k), b.stride[k] = grid.stride(k);
    return b;
  }
  std::int64_t lines() const {
    std::int64_t n = 1;
    for (int k = 0; k + 1 < N; ++k) n *= std::max(0, hi[k] - lo[k]);
    return n;
  }
  // The same storage, axis k's nodes cut to [begin, end) (k < N - 1: the contiguous axis is
  // always whole).
  LineBox cut(int k, int begin, int end) const {
    LineBox b = *this;
    b.lo[k] = begin, b.hi[k] = end;
    return b;
  }
  // The indices of axes 0..N-2 of line `line`.
  std::array<int, N> indices(std::int64_t line) const {
    std::array<int, N> idx{};
    for (int k = N - 2; k >= 0; --k) {
      const int nk = hi[k] - lo[k];
      idx[k] = lo[k] + int(line % nk);
      line /= nk;
    }
    return idx;
  }
  // The next line's indices (an odometer).
  void advance(std::array<int, N>& idx) const {
    for (int k = N - 2; k >= 0 && ++idx[k] == hi[k]; --k) idx[k] = lo[k];
  }
  std::int64_t offset(const std::array<int, N>& idx) const {
    std::int64_t f = 0;
    for (int k = 0; k + 1 < N; ++k) f += (idx[k] - stored_lo[k]) * stride[k];
    return f;
  }
};

}  // namespace hjzones::detail
