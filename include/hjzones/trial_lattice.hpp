// Initial states of the completeness protocol on a lattice (verification.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace hjzones {

// A rank-1 lattice of n >= 1 points in the unit square, shifted (mod 1) by a random vector of
// `seed` (Cranley-Patterson rotation): u_i = frac(i (1, a) / n + shift), i = 0..n-1. The
// generator a is the one of up to 1000 candidates coprime with n whose shortest lattice vector
// on the torus is longest, so that no two points crowd (a rank-1 lattice is a group: its
// smallest point distance is its shortest nonzero point's norm).
std::vector<std::array<double, 2>> plane_lattice(int n, std::uint64_t seed);

// u in [0, 1) mapped onto [lo, hi] with density growing towards 0: t = 2 u - 1, x = hi t^2 for
// t >= 0 and lo t^2 below, so that each side of 0 gets half the points and |x| < r takes a
// share sqrt(r / span) of a side. Uniform, lo + u (hi - lo), if 0 is not inside (lo, hi).
double dense_near_zero(double u, double lo, double hi);

// A 64-bit hash of (seed, index) (splitmix64): per-item seeds that do not depend on the order
// or thread in which items are processed.
std::uint64_t item_seed(std::uint64_t seed, std::uint64_t index);

}  // namespace hjzones
