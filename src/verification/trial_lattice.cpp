#include "hjzones/trial_lattice.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace hjzones {

std::uint64_t item_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + index + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {

// The distance of t to the nearest integer.
double torus(double t) {
  return std::abs(t - std::round(t));
}

// The shortest nonzero vector of the lattice of generator (1, a) mod n.
double shortest_vector(int n, int a) {
  double best = 2;
  for (int i = 1; i < n; ++i) {
    const double x = torus(double(i) / n);
    const double y = torus(double((std::int64_t(i) * a) % n) / n);
    best = std::min(best, x * x + y * y);
  }
  return std::sqrt(best);
}

}  // namespace

std::vector<std::array<double, 2>> plane_lattice(int n, std::uint64_t seed) {
  if (n < 1) throw std::invalid_argument("plane_lattice: n must be >= 1, got " + std::to_string(n));
  int a = 1;
  if (n > 2) {
    const int candidates = std::min(n - 1, 1000);
    double longest = -1;
    for (int c = 0; c < candidates; ++c) {
      const int g = 1 + int(std::int64_t(c) * (n - 1) / candidates);
      if (std::gcd(g, n) != 1) continue;
      const double d = shortest_vector(n, g);
      if (d > longest) longest = d, a = g;
    }
  }
  const double s0 = double(item_seed(seed, 0) >> 11) * 0x1.0p-53;
  const double s1 = double(item_seed(seed, 1) >> 11) * 0x1.0p-53;
  std::vector<std::array<double, 2>> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double x = double(i) / n + s0, y = double((std::int64_t(i) * a) % n) / n + s1;
    out[std::size_t(i)] = {x - std::floor(x), y - std::floor(y)};
  }
  return out;
}

double dense_near_zero(double u, double lo, double hi) {
  if (!(lo < 0 && hi > 0)) return lo + u * (hi - lo);
  const double t = 2 * u - 1;
  return t >= 0 ? hi * t * t : lo * t * t;
}

}  // namespace hjzones
