// The two-player counterexample search (verification.hpp).

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "hjzones/trial_lattice.hpp"
#include "hjzones/verification.hpp"
#include "verification_engine.hpp"

namespace hjzones {

void FalsifyOptions::validate() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("FalsifyOptions.{} {}", field, why));
  };
  if (states < 1) fail("states", fmt::format("must be >= 1, got {}", states));
  if (!(band > 0 && std::isfinite(band))) fail("band", fmt::format("must be > 0, got {}", band));
  if (!(random_share >= 0 && random_share <= 1))
    fail("random_share", fmt::format("must be in [0, 1], got {}", random_share));
  if (pieces < 1 || pieces > 16) fail("pieces", fmt::format("must be in 1..16, got {}", pieces));
  if (evaluations < 100) fail("evaluations", fmt::format("must be >= 100, got {}", evaluations));
  if (!(search_step > 0 && search_step <= 0.25))
    fail("search_step", fmt::format("must be in (0, 0.25] s, got {}", search_step));
  if (!(margin >= 0 && std::isfinite(margin)))
    fail("margin", fmt::format("must be >= 0, got {}", margin));
  if (threads < 0 || threads > max_threads)
    fail("threads", fmt::format("must be in [0, {}], got {}", max_threads, threads));
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr int max_draws = 200000;  // per state, to find one in the band

// The search on checker Ck's model: the ego's steering is searched where that model lets it
// steer (the lane frame, the turn's free baseline), the rail's otherwise.
template <class Ck>
class Search {
  using Joint = typename Ck::Joint;
  using State = typename Ck::State;
  static constexpr int inputs_per_piece = Joint::ego_steers ? 4 : 3;

 public:
  Search(const Ck& c, const FalsifyOptions& o) : c_(c), o_(o) {}

  // State `index` of the search: drawn, then searched.
  SearchedState draw(int index, bool near) const {
    std::mt19937_64 rng(item_seed(o_.seed, std::uint64_t(index)));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int d = 0; d < max_draws; ++d) {
      State z;
      for (int k = 0; k < Ck::NJ; ++k) {
        const Axis& a = c_.axes[std::size_t(k)];
        const double hi = a.periodic ? a.upper : a.coordinate(a.points - 1);
        z[std::size_t(k)] = a.lower + unit(rng) * (hi - a.lower);
      }
      if (o_.at_start)
        for (int k : Joint::ego_axes)
          if (k != Joint::ego_speed_axis) z[std::size_t(k)] = 0;
      const double v = c_.zone_value(z);
      if (v > 0 && (!near || v <= o_.band)) {
        SearchedState s;
        s.index = index;
        s.state.assign(z.begin(), z.end());
        s.zone_value = v;
        s.near_boundary = near;
        s.at_box_face = c_.at_box_face(z);
        return s;
      }
    }
    throw std::runtime_error(
        fmt::format("no state with 0 < V{} found in {} random draws: the zone fills its grid",
                    near ? fmt::format(" <= {}", o_.band) : "", max_draws));
  }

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

  // J of plan x simulated at step h (and the trajectory, if wanted).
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
  double cost(const double* x) {
    ++evaluations_;
    return evaluate(x, o_.search_step).value;
  }

  // Searches from state s; fills s's results and returns the best plan.
  std::vector<double> search(SearchedState& s) {
    z0_ = Ck::to_state(s.state);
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
                               void* self) { return static_cast<Search*>(self)->cost(v); },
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
    s.best_value = best_f;
    s.evaluations = evaluations_;
    return best;
  }

  const Ck& checker() const { return c_; }
  static constexpr int per_piece() { return inputs_per_piece; }

 private:
  const Ck& c_;
  const FalsifyOptions& o_;
  State z0_{};
  int evaluations_ = 0;
};

template <class Ck>
FalsifyResult falsify_maneuver(const Ck& c, const FalsifyOptions& o,
                               const VerificationProgress& progress, Clock::time_point start,
                               SlabComm* ranks) {
  using M = typename Ck::Maneuver;
  FalsifyResult r;
  for (const Axis& a : c.axes) r.axis_names.push_back(a.name);
  const int n = o.states;
  const int near = int(std::lround(n * (1 - o.random_share)));
  r.searched.resize(std::size_t(n));
  std::vector<std::optional<Counterexample>> found(static_cast<std::size_t>(n));
  std::vector<char> finished(std::size_t(n), 0);
  const bool stop = detail::for_each_item(
      n, o.threads, finished, progress,
      [&](std::int64_t i) {
        Search<Ck> search(c, o);
        SearchedState s = search.draw(int(i), i < near);
        const std::vector<double> plan = search.search(s);
        if (s.best_value <= 0) {
          JointTrajectory<Ck::NJ> tr;
          const TrajectoryValue fine = search.evaluate(plan.data(), reference_step, &tr);
          if (fine.value <= 0) {  // J_baseline for the baseline (no completion asked)
            s.counterexample = true;
            Counterexample ce;
            ce.index = i;
            ce.state = s.state;
            ce.zone_value = s.zone_value;
            ce.piece_seconds = c.scenario.horizon / o.pieces;
            for (int p = 0; p < o.pieces; ++p) {
              const auto in = search.inputs(plan.data(), p);
              ce.inputs.push_back(
                  {in.ego.accel, in.ego.steer, in.contender.accel, in.contender.steer});
            }
            ce.value = fine;
            const double hit = c.zone ? fine.hit_time : fine.contact_time;
            ce.leaving_axis = c.leaving_axis(tr.states, std::size_t(std::lround(hit / tr.step)));
            ce.run = c.world_run(tr, fine);
            found[std::size_t(i)] = std::move(ce);
          }
        }
        r.searched[std::size_t(i)] = std::move(s);
      },
      ranks);
  detail::gather_items(
      ranks, n, finished,
      [&](detail::RecordWriter& w, std::int64_t i) {
        w.field(r.searched[std::size_t(i)]);
        w.field(found[std::size_t(i)].has_value());
        if (found[std::size_t(i)]) w.field(*found[std::size_t(i)]);
      },
      [&](detail::RecordReader& rd) {
        SearchedState s = rd.record<SearchedState>();
        const std::int64_t i = s.index;
        r.searched[std::size_t(i)] = std::move(s);
        if (rd.take() != 0) found[std::size_t(i)] = rd.record<Counterexample>();
        return i;
      });
  std::vector<SearchedState> kept;
  for (int i = 0; i < n; ++i) {
    if (!finished[std::size_t(i)]) continue;
    if (found[std::size_t(i)]) {
      found[std::size_t(i)]->searched = int(kept.size());
      r.counterexamples.push_back(std::move(*found[std::size_t(i)]));
    }
    kept.push_back(std::move(r.searched[std::size_t(i)]));
  }
  r.searched = std::move(kept);

  FalsifySummary& s = r.summary;
  s.dataset = std::string(to_string(o.dataset));
  s.maneuver = std::string(M::title);
  s.interrupted = stop;
  s.states = std::int64_t(r.searched.size());
  double top = 0;
  for (const SearchedState& x : r.searched) s.near_boundary += x.near_boundary;
  for (const Counterexample& ce : r.counterexamples) top = std::max(top, ce.zone_value);
  s.histogram.assign(std::size_t(std::max(1.0, std::ceil(top / 0.5))), 0);
  std::vector<std::int64_t> leaving(r.axis_names.size(), 0);
  for (const Counterexample& ce : r.counterexamples) {
    ++s.counterexamples;
    const SearchedState& from = r.searched[std::size_t(ce.searched)];
    s.near_counterexamples += from.near_boundary;
    s.face_counterexamples += from.at_box_face;
    s.leaving_counterexamples += ce.leaves_box();
    if (ce.leaves_box()) ++leaving[std::size_t(ce.leaving_axis)];
    if (!ce.leaves_box()) s.max_inside_value = std::max(s.max_inside_value, ce.zone_value);
    s.max_value = std::max(s.max_value, ce.zone_value);
    s.mean_value += ce.zone_value;
    ++s.histogram[std::min(s.histogram.size() - 1, std::size_t(ce.zone_value / 0.5))];
  }
  for (std::size_t k = 0; k < leaving.size(); ++k)
    if (leaving[k] > 0) s.leaving_by_axis.emplace_back(r.axis_names[k], leaving[k]);
  if (s.counterexamples) s.mean_value /= double(s.counterexamples);
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

}  // namespace

FalsifyResult falsify_zone(const Zone& zone, const FalsifyOptions& options,
                           const VerificationProgress& progress, SlabComm* ranks) {
  options.validate();
  const auto start = Clock::now();  // the checker's model included
  return detail::visit_checker(zone, options.dataset, options.safety_buffer, [&](const auto& c) {
    return falsify_maneuver(c, options, progress, start, ranks);
  });
}

std::string FalsifySummary::report() const {
  auto leaving_along = [&] {
    std::vector<std::string> parts;
    for (const auto& [axis, count] : leaving_by_axis)
      parts.push_back(fmt::format("{} {}", axis, count));
    return parts.empty() ? std::string() : fmt::format(" (first along {})", fmt::join(parts, ", "));
  };
  std::string out = fmt::format(
      "{} {}: {} states searched ({} near the boundary) in {:.1f} s, {:.1f} states/s{}\n", maneuver,
      dataset, states, near_boundary, seconds, seconds > 0 ? double(states) / seconds : 0.0,
      interrupted ? " (interrupted)" : "");
  out += fmt::format(
      "  counterexamples: {} ({:.1f} %; {} of them near the boundary)", counterexamples,
      states ? 100.0 * double(counterexamples) / double(states) : 0.0, near_counterexamples);
  if (counterexamples)
    out += fmt::format(
        ", zone value mean {:.2f}, max {:.2f}\n  {} of them from within a cell of a box face, {} "
        "leaving the box before the collision{}; the largest zone value of those that stay "
        "inside {:.2f}",
        mean_value, max_value, face_counterexamples, leaving_counterexamples, leaving_along(),
        max_inside_value);
  out += "\n";
  if (counterexamples) {
    out += "  by zone value (empty bins left out):";
    for (std::size_t b = 0; b < histogram.size(); ++b)
      if (histogram[b] > 0)
        out +=
            fmt::format(" ({:.1f}, {:.1f}] {}", 0.5 * double(b), 0.5 * double(b + 1), histogram[b]);
    out += "\n";
  }
  return out;
}

}  // namespace hjzones
