// The two-player search for a collision from one state (PlanSearchOptions, verification.hpp),
// shared by the counterexample search (falsify.cpp, states outside a zone) and the tightness
// measure (tightness.cpp, states inside it), and the random draw of their states.
#pragma once

#include <nlopt.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "hjzones/trial_lattice.hpp"
#include "hjzones/verification.hpp"
#include "verification_engine.hpp"

namespace hjzones::detail {

// Random draws per state before a draw gives up: the accepted part of the box is then too small
// to sample (an empty zone, or a zone that fills its box).
inline constexpr int max_draws = 200000;

// The state drawn for item `index` of a search seeded `seed`: uniform in the grid's box (the
// ego's axes but its speed at 0 if at_start) until accept(V) holds; nothing after max_draws. The
// state depends on (seed, index) alone.
template <class Ck, class Accept>
std::optional<std::pair<typename Ck::State, double>> draw_state(const Ck& c, std::uint64_t seed,
                                                                std::int64_t index, bool at_start,
                                                                Accept accept) {
  using Joint = typename Ck::Joint;
  std::mt19937_64 rng(item_seed(seed, std::uint64_t(index)));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int d = 0; d < max_draws; ++d) {
    typename Ck::State z;
    for (int k = 0; k < Ck::NJ; ++k) {
      const Axis& a = c.axes[std::size_t(k)];
      const double hi = a.periodic ? a.upper : a.coordinate(a.points - 1);
      z[std::size_t(k)] = a.lower + unit(rng) * (hi - a.lower);
    }
    if (at_start)
      for (int k : Joint::ego_axes)
        if (k != Joint::ego_speed_axis) z[std::size_t(k)] = 0;
    const double v = c.zone_value(z);
    if (accept(v)) return std::pair{z, v};
  }
  return std::nullopt;
}

// The search on checker Ck's model: the ego's steering is searched where that model lets it
// steer (the lane frame, the turn's free baseline), the rail's otherwise.
template <class Ck>
class PlanSearch {
  using Joint = typename Ck::Joint;
  using State = typename Ck::State;
  static constexpr int inputs_per_piece = Joint::ego_steers ? 4 : 3;

 public:
  PlanSearch(const Ck& c, const PlanSearchOptions& o) : c_(c), o_(o) {}

  // The inputs of plan x at piece p.
  systems::JointInputs<double> inputs(const double* x, int p) const {
    const double* u = x + p * inputs_per_piece;
    const Joint& j = c_.joint();
    systems::JointInputs<double> in;
    in.ego.accel = accel_from_unit(j.ego, u[0]);
    if constexpr (Joint::ego_steers)
      in.ego.steer = u[1] * j.ego.steer_max, u += 1;
    else
      in.ego.steer = j.rail_steer;
    in.contender = {accel_from_unit(j.contender, u[1]), u[2] * j.contender.steer_max};
    return in;
  }
  // Per piece: (a_E, delta_E, a_C, delta_C) of plan x.
  std::vector<std::array<double, 4>> piece_inputs(const std::vector<double>& x) const {
    std::vector<std::array<double, 4>> out;
    for (int p = 0; p < o_.pieces; ++p) {
      const auto in = inputs(x.data(), p);
      out.push_back({in.ego.accel, in.ego.steer, in.contender.accel, in.contender.steer});
    }
    return out;
  }

  // J of plan x from the searched state, simulated at step h (and the trajectory, if wanted).
  TrajectoryValue evaluate(const double* x, double h,
                           JointTrajectory<Ck::NJ>* keep = nullptr) const {
    const int steps = std::max(1, int(std::ceil(c_.scenario.horizon / h - 1e-9)));
    const double step = c_.scenario.horizon / steps;
    auto tr = simulate_joint(
        c_.joint(), z0_, steps, step,
        [&](int k, const State&) {
          return inputs(x, std::min(o_.pieces - 1, k * o_.pieces / steps));
        },
        [](int, const State&) { return false; });
    std::vector<typename Ck::EgoState> ego;
    ego.reserve(tr.states.size());
    for (const State& z : tr.states) ego.push_back(ego_part<Joint>(z));
    const std::vector<double> e = c_.completion(std::span<const typename Ck::EgoState>(ego));
    const TrajectoryValue v = trajectory_value(c_.model, std::span<const State>(tr.states),
                                               std::span<const double>(e), step);
    if (keep) *keep = std::move(tr);
    return v;
  }

  // Searches from state z0: the best plan found, its J at the search step and the simulations
  // spent. A collision found only along a path that leaves the modelling box before it is
  // searched for once more with such paths penalised, for one inside the box: the zone's model
  // holds no path that leaves it, so the instruments count only those inside (a miss hidden
  // behind a path that leaves the box would otherwise go unreported).
  struct Found {
    std::vector<double> plan;
    double value = std::numeric_limits<double>::infinity();
    int evaluations = 0;
  };
  Found search(const State& z0) {
    z0_ = z0;
    Found any = search_once(false);
    if (!(any.value <= 0) || !leaves_box(any.plan)) return any;
    Found inside = search_once(true);
    inside.evaluations += any.evaluations;
    if (inside.value <= 0) return inside;  // its penalised cost is its J
    any.evaluations = inside.evaluations;
    return any;
  }

 private:
  std::size_t hit_index(const TrajectoryValue& v, double step) const {
    return std::size_t(std::lround((c_.zone ? v.hit_time : v.contact_time) / step));
  }
  bool leaves_box(const std::vector<double>& plan) const {
    JointTrajectory<Ck::NJ> tr;
    const TrajectoryValue v = evaluate(plan.data(), o_.search_step, &tr);
    return v.value <= 0 && c_.box_excess(tr.states, hit_index(v, tr.step)) > 0;
  }
  // A plan's cost: J at the search step; with `inside_only_`, a collision along a path that leaves
  // the box costs 1 plus how far it goes beyond it (in grid spacings), so that none is a goal and
  // the search is led back inside.
  double cost(const double* x) {
    ++evaluations_;
    if (!inside_only_) return evaluate(x, o_.search_step).value;
    JointTrajectory<Ck::NJ> tr;
    const TrajectoryValue v = evaluate(x, o_.search_step, &tr);
    if (!(v.value <= 0)) return v.value;
    const double excess = c_.box_excess(tr.states, hit_index(v, tr.step));
    return excess > 0 ? 1 + excess : v.value;
  }

  Found search_once(bool inside_only) {
    inside_only_ = inside_only;
    evaluations_ = 0;
    const int n = o_.pieces * inputs_per_piece;
    const double goal = -o_.margin;
    std::vector<double> best(std::size_t(n), 0.0);
    double best_f = std::numeric_limits<double>::infinity();
    // Constant bang-bang plans: every input at -1, 0 or 1 throughout.
    std::vector<std::pair<double, std::vector<double>>> starts;
    int combos = 1;
    for (int k = 0; k < inputs_per_piece; ++k) combos *= 3;
    std::vector<double> x(static_cast<std::size_t>(n));
    for (int code = 0; code < combos; ++code) {
      int rest = code;
      for (int k = 0; k < inputs_per_piece; ++k, rest /= 3)
        for (int p = 0; p < o_.pieces; ++p)
          x[std::size_t(p * inputs_per_piece + k)] = rest % 3 - 1.0;
      starts.emplace_back(cost(x.data()), x);
      if (starts.back().first < best_f) best_f = starts.back().first, best = x;
      if (best_f <= goal) break;
    }
    auto optimise = [&](nlopt::opt& opt, std::vector<double> start, int budget) {
      const int left = std::min(budget, o_.evaluations - evaluations_);
      if (left <= n + 2 || best_f <= goal) return;
      opt.set_lower_bounds(std::vector<double>(std::size_t(n), -1.0));
      opt.set_upper_bounds(std::vector<double>(std::size_t(n), 1.0));
      opt.set_min_objective([](unsigned, const double* v, double*,
                               void* self) { return static_cast<PlanSearch*>(self)->cost(v); },
                            this);
      opt.set_stopval(goal);
      opt.set_maxeval(left);
      double f = 0;
      try {
        opt.optimize(start, f);
      } catch (const nlopt::roundoff_limited&) {
      }
      if (f < best_f) best_f = f, best = start;
    };
    std::sort(starts.begin(), starts.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t k = 0; k < std::min<std::size_t>(2, starts.size()); ++k) {
      nlopt::opt local(nlopt::LN_BOBYQA, unsigned(n));
      local.set_xtol_abs(1e-3);
      local.set_initial_step(0.5);
      optimise(local, starts[k].second, o_.evaluations / 4);
    }
    {
      nlopt::opt global(nlopt::G_MLSL_LDS, unsigned(n));
      nlopt::opt local(nlopt::LN_BOBYQA, unsigned(n));
      local.set_xtol_abs(1e-3);
      local.set_maxeval(150);
      local.set_stopval(goal);
      global.set_local_optimizer(local);
      optimise(global, best, o_.evaluations);
    }
    return {std::move(best), best_f, evaluations_};
  }

  const Ck& c_;
  const PlanSearchOptions& o_;
  State z0_{};
  int evaluations_ = 0;
  bool inside_only_ = false;
};

}  // namespace hjzones::detail
