// Simulation of a maneuver's joint model outside the grid, for verification: both vehicles
// driven by given inputs through exactly the zone's model (the joint system's f, its inputs
// clipped to the admissible set with the speed saturation, world.hpp's admissible_inputs),
// integrated with RK4; and the zone's value along one trajectory.
//
// The zone's value along a trajectory z_0..z_n sampled every h seconds (ego part e_k):
//   E_k = min_{k' >= k} max(G_E(e_k'), max_{k <= j <= k'} c(e_j))   completion by the horizon
//   E_k = max(G_E(e_n), max_{j >= k} c(e_j))                          completion at the horizon
//   J   = min_k max(G_col(z_k), E_k, max_{j <= k} p(e_j)),   J_baseline = min_k G_col(z_k)
// with G_E, G_col and the optional constraints c and p the maneuver model's level functions
// (-inf without one; c includes p). J <= 0 iff the vehicles collide at a sample and the ego
// completes its maneuver from there (holding c from the collision and p from the start until it
// has): the event whose possibility defines the zone. completion_levels returns
// max(E_k, max_{j <= k} p(e_j)). The zone's exact value at z_0 is the minimum of J over all
// admissible inputs, so J of any one trajectory bounds it from above, and J <= 0 at a state with
// zone value > 0 is a counterexample to the zone's completeness.
//
// Sampling: between two samples the centre distance can dip below its sampled minimum by at
// most |v_rel|^2 h^2 / (8 d) for a pass at distance d; at h = 0.01 s, 30 m/s and d = 2.5 m that
// is 0.5 mm, far below any grid's resolution.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "hjzones/scenario.hpp"
#include "hjzones/system.hpp"
#include "hjzones/systems/vehicle.hpp"
#include "hjzones/world.hpp"

namespace hjzones {

// The sampled joint states of a simulation and the inputs between them: inputs[k] is held over
// [k step, (k + 1) step] and takes states[k] to states[k + 1].
template <int N>
struct JointTrajectory {
  double step = 0;  // s
  std::vector<std::array<double, N>> states;
  std::vector<systems::JointInputs<double>> inputs;
};

// The ego model's coordinates of a joint state (Joint::ego_axes).
template <class Joint>
std::array<double, Joint::ego_axes.size()> ego_part(const std::array<double, Joint::dimension>& z) {
  std::array<double, Joint::ego_axes.size()> e{};
  for (std::size_t k = 0; k < e.size(); ++k) e[k] = z[Joint::ego_axes[k]];
  return e;
}

// The joint trajectory from `start` over at most `steps` steps of h seconds: control(k, z_k)
// gives both vehicles' inputs for step k, clipped by admissible_inputs with the joint's limits,
// integrated with RK4. It ends early after the first state z_k (k >= 0) for which done(k, z_k)
// is true.
template <class Joint, class Control, class Done>
JointTrajectory<Joint::dimension> simulate_joint(const Joint& joint,
                                                 const std::array<double, Joint::dimension>& start,
                                                 int steps, double h, Control control, Done done) {
  JointTrajectory<Joint::dimension> out{h, {start}, {}};
  out.states.reserve(std::size_t(steps) + 1);
  out.inputs.reserve(std::size_t(steps));
  for (int k = 0; k < steps && !done(k, out.states.back()); ++k) {
    const std::array<double, Joint::dimension>& z = out.states.back();
    systems::JointInputs<double> u = control(k, z);
    u.ego = admissible_inputs(joint.ego, z[Joint::ego_speed_axis], u.ego, h);
    u.contender =
        admissible_inputs(joint.contender, z[Joint::contender_speed_axis], u.contender, h);
    out.inputs.push_back(u);
    out.states.push_back(rk4_step(joint, z, u, h));
  }
  return out;
}

// E_k of the ego states e_0..e_n (above).
template <class Model, std::size_t NE>
std::vector<double> completion_levels(const Model& model,
                                      std::span<const std::array<double, NE>> ego,
                                      Completion completion) {
  constexpr int N = int(NE);
  constexpr double none = -std::numeric_limits<double>::infinity();
  auto path = [&](const std::array<double, NE>& e) {
    if constexpr (requires { model.path_constraint(trig_point<N>(e)); })
      return double(model.path_constraint(trig_point<N>(e)));
    return none;
  };
  auto constraint = [&](const std::array<double, NE>& e) {
    double c = path(e);
    if constexpr (requires { model.constraint(trig_point<N>(e)); })
      c = std::max(c, double(model.constraint(trig_point<N>(e))));
    return c;
  };
  std::vector<double> level(ego.size());
  if (ego.empty()) return level;
  const std::size_t n = ego.size() - 1;
  level[n] = std::max(double(model.completion(trig_point<N>(ego[n]))), constraint(ego[n]));
  for (std::size_t k = n; k-- > 0;) {
    const double later =
        completion == Completion::ByHorizon
            ? std::min(double(model.completion(trig_point<N>(ego[k]))), level[k + 1])
            : level[k + 1];
    level[k] = std::max(constraint(ego[k]), later);
  }
  double held = none;  // p from the start
  for (std::size_t k = 0; k <= n; ++k)
    level[k] = std::max(level[k], held = std::max(held, path(ego[k])));
  return level;
}

// The zone's value along a trajectory (above) and its closest approach.
struct TrajectoryValue {
  double value = std::numeric_limits<double>::infinity();             // J
  double baseline = std::numeric_limits<double>::infinity();          // J_baseline
  double closest_distance = std::numeric_limits<double>::infinity();  // centre distance (m)
  double closest_time = 0;                                            // s
  // The first sample time at which max(G_col, E_k) <= 0 (zone) or G_col <= 0 (baseline); NaN
  // if there is none.
  double hit_time = std::numeric_limits<double>::quiet_NaN();
  double contact_time = std::numeric_limits<double>::quiet_NaN();
};

// J and J_baseline of joint states z_0.. sampled every `step` seconds, with E_k given (one per
// state, or more: a trajectory that ended early uses the first ones). The model's collision
// level is the centre distance minus its collision radius model.r_col.
template <class Model, std::size_t NJ>
TrajectoryValue trajectory_value(const Model& model, std::span<const std::array<double, NJ>> z,
                                 std::span<const double> completion, double step) {
  const double r_col = model.r_col;
  constexpr int N = int(NJ);
  TrajectoryValue out;
  for (std::size_t k = 0; k < z.size(); ++k) {
    const double g = model.collision(trig_point<N>(z[k]));
    const double v = std::max(g, completion[k]), t = double(k) * step;
    if (g + r_col < out.closest_distance) out.closest_distance = g + r_col, out.closest_time = t;
    if (g <= 0 && std::isnan(out.contact_time)) out.contact_time = t;
    if (v <= 0 && std::isnan(out.hit_time)) out.hit_time = t;
    out.baseline = std::min(out.baseline, g);
    out.value = std::min(out.value, v);
  }
  return out;
}

// Both at once for a whole joint trajectory, E_k from its own ego part.
template <class Model, int NJ>
TrajectoryValue trajectory_value(const Model& model, const JointTrajectory<NJ>& tr,
                                 Completion completion) {
  using Joint = decltype(model.joint);
  std::vector<std::array<double, Joint::ego_axes.size()>> ego;
  ego.reserve(tr.states.size());
  for (const auto& z : tr.states) ego.push_back(ego_part<Joint>(z));
  const std::vector<double> e = completion_levels(
      model, std::span<const std::array<double, Joint::ego_axes.size()>>(ego), completion);
  return trajectory_value(model, std::span<const std::array<double, std::size_t(NJ)>>(tr.states),
                          std::span<const double>(e), tr.step);
}

}  // namespace hjzones
