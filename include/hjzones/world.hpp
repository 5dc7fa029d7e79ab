// The ego's reference trajectories outside the grid (verification, queries): their samples,
// the admissible inputs along them and the RK4 integrator, over the world geometry of
// geometry.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "hjzones/geometry.hpp"
#include "hjzones/system.hpp"
#include "hjzones/systems/vehicle.hpp"

namespace hjzones {

// The sampled ego states of a reference trajectory and the inputs between them: inputs[k] is
// held over [k step, (k + 1) step] and takes states[k] to states[k + 1]; states.size() =
// inputs.size() + 1, the last state at the horizon. States are in the ego model's coordinates.
template <int N>
struct EgoTrajectory {
  double step;  // s
  std::vector<std::array<double, N>> states;
  std::vector<systems::VehicleInputs<double>> inputs;
};

// The integration step of the reference trajectories (s): the controllers' gains are a few
// 1/s, so 0.01 s resolves them, and RK4 at it is accurate far beyond what a zone grid resolves.
inline constexpr double reference_step = 0.01;

// The inputs u of a vehicle at speed v clipped to what its model admits over a step of h
// seconds: |steer| <= steer_max and the acceleration in admissible_accel(v), narrowed further
// so that the speed does not cross its bounds within the step (the discrete form of the model's
// speed saturation).
inline systems::VehicleInputs<double> admissible_inputs(const systems::VehicleLimits& lim, double v,
                                                        systems::VehicleInputs<double> u,
                                                        double h) {
  const RateRange<double> a = systems::admissible_accel(lim, v);
  u.accel = std::clamp(u.accel, std::max(a.lo, std::min(0.0, (lim.speed_min - v) / h)),
                       std::min(a.hi, std::max(0.0, (lim.speed_max - v) / h)));
  u.steer = std::clamp(u.steer, -lim.steer_max, lim.steer_max);
  return u;
}

// The acceleration of a unit input u in [-1, 1]: u accel_max for u >= 0, -u accel_min below
// (the optimisers' variables, adversary.hpp and verification.hpp).
inline double accel_from_unit(const systems::VehicleLimits& lim, double u) {
  return u >= 0 ? u * lim.accel_max : -u * lim.accel_min;
}

// The point x with sin and cos of each coordinate, as the models' dynamics take it.
template <int N>
Point<double, N> trig_point(const std::array<double, N>& x) {
  Point<double, N> p;
  for (int k = 0; k < N; ++k) p.x[k] = x[k], p.sin[k] = std::sin(x[k]), p.cos[k] = std::cos(x[k]);
  return p;
}

// One classical Runge-Kutta step of h seconds of system.dynamics(x, u), inputs u held.
template <class System, std::size_t N, class Inputs>
std::array<double, N> rk4_step(const System& system, const std::array<double, N>& x,
                               const Inputs& u, double h) {
  auto f = [&](const std::array<double, N>& y) {
    return system.dynamics(trig_point<int(N)>(y), u);
  };
  auto plus = [](std::array<double, N> y, const std::array<double, N>& k, double w) {
    for (std::size_t i = 0; i < N; ++i) y[i] += w * k[i];
    return y;
  };
  const auto k1 = f(x);
  const auto k2 = f(plus(x, k1, h / 2));
  const auto k3 = f(plus(x, k2, h / 2));
  const auto k4 = f(plus(x, k3, h));
  std::array<double, N> next = x;
  for (std::size_t i = 0; i < N; ++i) next[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return next;
}

// The ego's trajectory over [0, horizon] from `start` under the inputs control(state), each
// held for one step of at most max_step (the horizon divided evenly) and integrated with RK4.
// Inputs are clipped by admissible_inputs at the step's start. Ego is an ego
// model (LaneFrameEgo, RailEgo): limits in `ego`, the speed at axis `speed_axis`.
template <class Ego, class Control>
EgoTrajectory<Ego::dimension> simulate_ego(const Ego& ego,
                                           const std::array<double, Ego::dimension>& start,
                                           double horizon, double max_step, Control control) {
  constexpr int N = Ego::dimension;
  if (!(horizon > 0 && std::isfinite(horizon)))
    throw std::invalid_argument("simulate_ego: horizon must be > 0, got " +
                                std::to_string(horizon));
  if (!(max_step > 0))
    throw std::invalid_argument("simulate_ego: step must be > 0, got " + std::to_string(max_step));
  const auto steps = static_cast<std::size_t>(std::ceil(horizon / max_step));
  const double h = horizon / double(steps);
  const systems::VehicleLimits& lim = ego.ego;

  EgoTrajectory<N> out{h, {start}, {}};
  out.states.reserve(steps + 1);
  out.inputs.reserve(steps);
  for (std::size_t n = 0; n < steps; ++n) {
    const std::array<double, N>& x = out.states.back();
    const systems::VehicleInputs<double> u =
        admissible_inputs(lim, x[Ego::speed_axis], control(x), h);
    out.inputs.push_back(u);
    out.states.push_back(rk4_step(ego, x, u, h));
  }
  return out;
}

}  // namespace hjzones
