// A unit-stride loop over the points 0..n-1 of a line in whole vectors only. GCC vectorises a
// loop of unknown trip count into vectors plus a remainder loop of single points: on a line of
// 52 nodes and 16 float lanes (AVX-512) that remainder is 4 points, and in WENO5 it took 41 % of
// the stage's time (perf). Here the points go in blocks of a constant `whole_vector_block`, the
// last block moved back to end at point n - 1: it recomputes up to block - 1 points of the block
// before it, to the same values, since each point's result depends on its own inputs only. So
// `body(i)` must write only outputs that no other point reads (no update in place).
#pragma once

#include <algorithm>

namespace hjzones::detail {

// One vector of floats: 16 with AVX-512, else 8 (AVX2; two SSE vectors). A block of two AVX2
// vectors would compute 64 points for a 52-node line where 8 compute 56.
#if defined(__AVX512F__)
inline constexpr int whole_vector_block = 16;
#else
inline constexpr int whole_vector_block = 8;
#endif

template <class Body>
[[gnu::always_inline]] inline void for_each_point_in_whole_vectors(int n, Body&& body) {
  constexpr int w = whole_vector_block;
  if (n < w) {  // a line shorter than one block: the plain loop
#pragma omp simd
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  for (int start = 0;; start += w) {
    const int first = std::min(start, n - w);
#pragma omp simd
    for (int l = 0; l < w; ++l) body(first + l);
    if (first == n - w) break;
  }
}

}  // namespace hjzones::detail
