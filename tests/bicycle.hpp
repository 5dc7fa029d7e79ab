// A kinematic bicycle integrated in the world frame with the dynamics restated here
// (docs/zones.md), for re-simulating the instruments' trajectories independently: explicit RK4,
// the inputs held over a step, the speed clipped into its bounds.
#pragma once

#include <algorithm>
#include <cmath>

#include "hjzones/systems/vehicle.hpp"

namespace hjzones::test_fixtures {

struct Bicycle {
  double x, y, psi, v;
};

inline Bicycle step(const Bicycle& b, double a, double delta, const systems::VehicleLimits& l,
                    double h) {
  auto f = [&](const Bicycle& s) {
    return Bicycle{s.v * std::cos(s.psi), s.v * std::sin(s.psi),
                   s.v * std::tan(delta) / l.wheelbase, a};
  };
  auto add = [](Bicycle s, const Bicycle& k, double w) {
    return Bicycle{s.x + w * k.x, s.y + w * k.y, s.psi + w * k.psi, s.v + w * k.v};
  };
  const Bicycle k1 = f(b), k2 = f(add(b, k1, h / 2)), k3 = f(add(b, k2, h / 2)),
                k4 = f(add(b, k3, h));
  Bicycle n{b.x + h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
            b.y + h / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
            b.psi + h / 6 * (k1.psi + 2 * k2.psi + 2 * k3.psi + k4.psi),
            b.v + h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v)};
  n.v = std::clamp(n.v, l.speed_min, l.speed_max);
  return n;
}

}  // namespace hjzones::test_fixtures
