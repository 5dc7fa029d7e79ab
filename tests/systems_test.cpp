// Closed-form Hamiltonians against brute-force optimisation over sampled inputs, and the
// partial bounds against finite differences of H in p.
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "hjzones/systems/air3d.hpp"
#include "hjzones/systems/dubins_car.hpp"
#include "hjzones/systems/single_integrator.hpp"

namespace hjzones {
namespace {

template <int N>
Point<double, N> point(const std::array<double, N>& x) {
  Point<double, N> p;
  for (int k = 0; k < N; ++k) p.x[k] = x[k], p.sin[k] = std::sin(x[k]), p.cos[k] = std::cos(x[k]);
  return p;
}

// opt over a grid of inputs u in [-1, 1]^m of the given objective function.
double brute_force(int samples, Objective o, const std::function<double(double)>& f) {
  double best = o == Objective::Minimise ? 1e300 : -1e300;
  for (int i = 0; i <= samples; ++i) {
    const double v = f(-1.0 + 2.0 * i / samples);
    best = o == Objective::Minimise ? std::min(best, v) : std::max(best, v);
  }
  return best;
}

TEST(Systems, DubinsHamiltonianIsTheOptimumOverInputs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-3, 3);
  for (auto o : {Objective::Minimise, Objective::Maximise}) {
    const systems::DubinsCar car{1.5, 0.7, o};
    for (int t = 0; t < 50; ++t) {
      const auto x = point<3>({d(rng), d(rng), d(rng)});
      const std::array<double, 3> p{d(rng), d(rng), d(rng)};
      const double bf = brute_force(200, o, [&](double u) {
        return p[0] * 1.5 * x.cos[2] + p[1] * 1.5 * x.sin[2] + p[2] * 0.7 * u;
      });
      EXPECT_NEAR(car.hamiltonian(x, p), bf, 1e-12);
      const auto u = car.optimal_inputs(x, p);
      EXPECT_NEAR(p[0] * 1.5 * x.cos[2] + p[1] * 1.5 * x.sin[2] + p[2] * u[0], bf, 1e-12);
    }
  }
}

TEST(Systems, Air3DHamiltonianIsMaxMinOverBothTurnRates) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> d(-8, 8);
  const systems::Air3D air;
  for (int t = 0; t < 30; ++t) {
    const auto x = point<3>({d(rng), d(rng), d(rng)});
    const std::array<double, 3> p{d(rng), d(rng), d(rng)};
    auto f = [&](double a, double b) {
      return p[0] * (-5 + 5 * x.cos[2] + a * x.x[1]) + p[1] * (5 * x.sin[2] - a * x.x[0]) +
             p[2] * (b - a);
    };
    // evader a maximises, pursuer b minimises; both enter linearly and separately
    const double bf = brute_force(100, Objective::Maximise, [&](double a) {
      return brute_force(100, Objective::Minimise, [&](double b) { return f(a, b); });
    });
    EXPECT_NEAR(air.hamiltonian(x, p), bf, 1e-9);
  }
}

TEST(Systems, PartialBoundsDominateDerivativesOfH) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> d(-6, 6);
  const systems::Air3D air;
  const systems::DubinsCar car;
  const systems::SingleIntegrator si{2.0};
  for (int t = 0; t < 200; ++t) {
    const auto x = point<3>({d(rng), d(rng), d(rng)});
    const std::array<double, 3> p{d(rng), d(rng), d(rng)};
    const auto ba = air.partial_bounds(x), bc = car.partial_bounds(x);
    const auto bs = si.partial_bounds(point<2>({x.x[0], x.x[1]}));
    for (int i = 0; i < 3; ++i) {
      auto q = p;
      const double h = 1e-6;
      q[i] += h;
      EXPECT_LE(std::abs(air.hamiltonian(x, q) - air.hamiltonian(x, p)) / h, ba[i] + 1e-6);
      EXPECT_LE(std::abs(car.hamiltonian(x, q) - car.hamiltonian(x, p)) / h, bc[i] + 1e-6);
      if (i < 2) {
        const auto x2 = point<2>({x.x[0], x.x[1]});
        const std::array<double, 2> p2{p[0], p[1]}, q2{q[0], q[1]};
        EXPECT_LE(std::abs(si.hamiltonian(x2, q2) - si.hamiltonian(x2, p2)) / h, bs[i] + 1e-6);
      }
    }
  }
}

}  // namespace
}  // namespace hjzones
