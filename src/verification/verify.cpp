// The paper's completeness protocol (verification.hpp).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "hjzones/trial_lattice.hpp"
#include "hjzones/verification.hpp"
#include "verification_engine.hpp"

namespace hjzones {

std::string_view to_string(TrialClass c) {
  constexpr std::string_view names[] = {"TP", "TN", "FP", "FN"};
  return names[int(c)];
}

TrialClass Trial::classify() const {
  if (predicted()) return observed ? TrialClass::TruePositive : TrialClass::FalsePositive;
  return observed ? TrialClass::FalseNegative : TrialClass::TrueNegative;
}

void VerifyOptions::validate() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("VerifyOptions.{} {}", field, why));
  };
  if (trials < 1) fail("trials", fmt::format("must be >= 1, got {}", trials));
  if (headings < 1) fail("headings", fmt::format("must be >= 1, got {}", headings));
  if (ego_speeds < 1) fail("ego_speeds", fmt::format("must be >= 1, got {}", ego_speeds));
  if (contender_speeds < 1)
    fail("contender_speeds", fmt::format("must be >= 1, got {}", contender_speeds));
  for (double p : profiles)
    if (!std::isfinite(p)) fail("profiles", "must be finite numbers");
  if (threads < 0 || threads > max_threads)
    fail("threads", fmt::format("must be in [0, {}], got {}", max_threads, threads));
  mpc.validate();
}

namespace {

using Clock = std::chrono::steady_clock;

// The lattice of initial states: slices (heading, ego speed, contender speed) times plane
// points, in that order (trial i is plane point i % plane of slice i / plane).
template <class M>
std::vector<std::array<double, M::Joint::dimension>> initial_states(const Scenario& sc,
                                                                    const VerifyOptions& o) {
  using Joint = typename M::Joint;
  constexpr int NJ = Joint::dimension;
  std::vector<int> slice_axes;
  const std::array<int, 2> plane = position_axes(ManeuverSpec(std::in_place_type<M>));
  std::vector<int> slice_counts;
  std::array<double, NJ> fixed{};
  const std::vector<int> start = start_axes(ManeuverSpec(std::in_place_type<M>));
  for (int k = 0; k < NJ; ++k) {
    const AxisRole role = M::axes[std::size_t(k)].role;
    const bool at_start = std::find(start.begin(), start.end(), k) != start.end();
    if (role == AxisRole::Periodic) {
      slice_axes.push_back(k), slice_counts.push_back(o.headings);
    } else if (role == AxisRole::EgoSpeed) {
      slice_axes.push_back(k), slice_counts.push_back(o.ego_speeds);
    } else if (role == AxisRole::ContenderSpeed) {
      slice_axes.push_back(k), slice_counts.push_back(o.contender_speeds);
    } else if (at_start) {
      const Axis& a = sc.axes[std::size_t(k)];
      if (!(a.lower <= 0 && 0 <= a.coordinate(a.points - 1)))
        throw std::invalid_argument(
            fmt::format("the protocol starts the maneuver at {} = 0, outside the grid's [{}, {}]",
                        a.name, a.lower, a.coordinate(a.points - 1)));
      fixed[std::size_t(k)] = 0;
    }
  }
  std::int64_t slices = 1;
  for (int c : slice_counts) slices *= c;
  const std::vector<std::array<double, 2>> points =
      plane_lattice(int((o.trials + slices - 1) / slices), o.seed);
  std::vector<std::array<double, NJ>> out;
  out.reserve(std::size_t(slices) * points.size());
  for (std::int64_t s = 0; s < slices; ++s) {
    std::array<double, NJ> z = fixed;
    std::int64_t rest = s;
    for (std::size_t j = 0; j < slice_axes.size(); ++j) {
      const int count = slice_counts[j], i = int(rest % count);
      rest /= count;
      const Axis& a = sc.axes[std::size_t(slice_axes[j])];
      z[std::size_t(slice_axes[j])] =
          a.periodic ? a.lower + (a.upper - a.lower) * i / count
                     : a.lower + (a.coordinate(a.points - 1) - a.lower) * (i + 0.5) / count;
    }
    for (const auto& u : points) {
      for (int j = 0; j < 2; ++j) {
        const Axis& a = sc.axes[std::size_t(plane[std::size_t(j)])];
        z[std::size_t(plane[std::size_t(j)])] =
            dense_near_zero(u[std::size_t(j)], a.lower, a.coordinate(a.points - 1));
      }
      out.push_back(z);
    }
  }
  return out;
}

// One run: the ego on its reference trajectory of `profile` (and `steering`, for the free ego),
// the contender driven by a fresh MPC, until the dataset's event (J <= 0) or the horizon.
template <int NJ>
struct Run {
  JointTrajectory<NJ> trajectory;
  TrajectoryValue value;
  bool completes = false;  // the ego's trajectory completes the maneuver (zone) at some step
};

// The ego's steering choices of checker Ck's runs (VerifyResult::steerings): the free ego's, or
// none where the ego drives its maneuver's reference trajectory.
template <class Ck>
std::vector<double> ego_steerings(const Ck& c) {
  if constexpr (Ck::steered_ego) {
    const auto s = c.model.free_steerings();
    return {s.begin(), s.end()};
  } else {
    return {};
  }
}

// The ego's trajectory of a run: its maneuver's reference at `profile`, or the free ego's at the
// profile's acceleration holding the steering choice `steering` (systems::FreeEgo: the rail's
// trajectory for the rail's steering, to rounding).
template <class Ck>
EgoTrajectory<Ck::NE> ego_trajectory(const Ck& c, const typename Ck::State& z0, double profile,
                                     int steering) {
  const Scenario& sc = c.scenario;
  const auto start = ego_part<typename Ck::Joint>(z0);
  if constexpr (Ck::steered_ego) {
    static_assert(Ck::Maneuver::profile_name == std::string_view("a_E"));
    const systems::FreeEgo ego(c.joint().ego);
    const double steer = c.model.free_steerings()[std::size_t(steering)];
    return simulate_ego(ego, start, sc.horizon, reference_step, [&](const typename Ck::EgoState&) {
      return systems::VehicleInputs<double>{profile, steer};
    });
  } else {
    return c.maneuver.reference_trajectory(sc.ego, start, sc.horizon, profile);
  }
}

template <class Ck>
Run<Ck::NJ> simulate_run(const Ck& c, const VerifyOptions& o, const typename Ck::State& z0,
                         double profile, int steering) {
  const Scenario& sc = c.scenario;
  const auto ego = ego_trajectory(c, z0, profile, steering);
  const std::vector<double> e = c.completion(std::span<const typename Ck::EgoState>(ego.states));
  Run<Ck::NJ> out;
  out.completes = std::any_of(e.begin(), e.end(), [](double v) { return v <= 0; });
  const int steps = int(ego.inputs.size());
  const double h = ego.step;
  if (!out.completes) {  // no collision can count: the ego never completes
    out.trajectory = {h, {z0}, {}};
    out.value =
        trajectory_value(c.model, std::span<const typename Ck::State>(out.trajectory.states),
                         std::span<const double>(e), h);
    return out;
  }
  ContenderMpc mpc(sc.contender, o.mpc);
  const int every = std::max(1, int(std::lround(o.mpc.period / h)));
  systems::VehicleInputs<double> contender{0, 0};
  const Frame origin{0, 0, 0};
  // The MPC sees the poses relative to each other only (its cost is a distance), which
  // world_poses gives for any joint state: the free ego's absolute position is not needed.
  out.trajectory = simulate_joint(
      c.joint(), z0, steps, h,
      [&](int k, const typename Ck::State& z) {
        if (k % every == 0) {
          const WorldPoses p = c.maneuver.world_poses(z, origin);
          contender = mpc.plan(p.ego, p.contender, sc.horizon - k * h);
        }
        return systems::JointInputs<double>{ego.inputs[std::size_t(k)], contender};
      },
      [&](int k, const typename Ck::State& z) {
        return std::max(c.collision(z), e[std::size_t(k)]) <= 0;
      });
  out.value = trajectory_value(c.model, std::span<const typename Ck::State>(out.trajectory.states),
                               std::span<const double>(e), h);
  return out;
}

template <class M>
std::vector<double> run_profiles(const M& m, const Scenario& sc, const VerifyOptions& o) {
  return o.profiles.empty() ? m.default_profiles(sc.ego) : o.profiles;
}

// Two records of one trial, equal in every field the trials file holds (NaN equal to NaN).
bool same_record(const Trial& a, const Trial& b) {
  auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  return a.index == b.index && a.state == b.state && same(a.zone_value, b.zone_value) &&
         a.observed == b.observed && a.profile == b.profile && same(a.value, b.value) &&
         same(a.closest_distance, b.closest_distance) && same(a.closest_time, b.closest_time) &&
         a.completing_runs == b.completing_runs && a.at_box_face == b.at_box_face &&
         a.leaving_axis == b.leaving_axis && a.steering == b.steering;
}

template <class Ck>
VerifyResult verify_maneuver(const Ck& c, const VerifyOptions& o,
                             const VerificationProgress& progress,
                             const std::vector<Trial>& finished_before, Clock::time_point start,
                             SlabComm* ranks) {
  using M = typename Ck::Maneuver;
  const auto states = initial_states<M>(c.scenario, o);
  VerifyResult r;
  for (const Axis& a : c.axes) r.axis_names.push_back(a.name);
  r.profiles = run_profiles(c.maneuver, c.scenario, o);
  r.profile_name = std::string(M::profile_name);
  r.steerings = ego_steerings(c);
  // The runs of a trial: every profile at the first steering choice (the maneuver's own: so a
  // trial the rail's ego observes is recorded as it is without the choices), then at the next.
  const int choices = std::max(1, int(r.steerings.size()));
  const std::int64_t n = std::int64_t(states.size());
  r.trials.resize(std::size_t(n));
  auto simulate_trial = [&](std::int64_t i) {
    const auto& z0 = states[std::size_t(i)];
    Trial t;
    t.index = i;
    t.state.assign(z0.begin(), z0.end());
    t.zone_value = c.zone_value(z0);
    t.at_box_face = c.at_box_face(z0);
    t.value = std::numeric_limits<double>::infinity();
    for (int s = 0; s < choices && !t.observed; ++s)
      for (std::size_t p = 0; p < r.profiles.size() && !t.observed; ++p) {
        const Run<Ck::NJ> run = simulate_run(c, o, z0, r.profiles[p], s);
        t.completing_runs += run.completes;
        const double j = c.zone ? run.value.value : run.value.baseline;
        if (j < t.value || (p == 0 && s == 0)) {
          t.value = j, t.profile = int(p);
          t.steering = r.steerings.empty() ? -1 : s;
          t.closest_distance = run.value.closest_distance;
          t.closest_time = run.value.closest_time;
          const double hit = c.zone ? run.value.hit_time : run.value.contact_time;
          const auto& tr = run.trajectory;
          t.leaving_axis =
              j <= 0 ? c.leaving_axis(tr.states, std::size_t(std::lround(hit / tr.step))) : -1;
        }
        t.observed = j <= 0;
      }
    return t;
  };
  // A resumed trial must be this run's: its state and zone value (the same lattice, zone file and
  // dataset), and for a few of them the whole record simulated again (the same profiles, buffer
  // and contender: the simulation is deterministic).
  std::vector<char> finished(std::size_t(n), 0);
  const std::size_t resumed = finished_before.size();
  for (std::size_t k = 0; k < resumed; ++k) {
    const Trial& t = finished_before[k];
    const std::size_t i = std::size_t(t.index);
    if (t.index < 0 || t.index >= n ||
        t.state != std::vector<double>(states[i].begin(), states[i].end()))
      throw std::invalid_argument(fmt::format(
          "resumed trial {} does not match this run's lattice (another zone file, seed or "
          "lattice options)",
          t.index));
    if (t.zone_value != c.zone_value(states[i]))
      throw std::invalid_argument(fmt::format(
          "resumed trial {} has zone value {} where this run's {} has {} (another zone file or "
          "dataset)",
          t.index, t.zone_value, to_string(o.dataset), c.zone_value(states[i])));
    // A run of the free ego names its steering choice, any other none (a rail ego's trials file
    // of the turn's baseline, say, written before its ego was free).
    const bool steered = !r.steerings.empty() && t.profile >= 0;
    if (t.steering < (steered ? 0 : -1) || t.steering >= (steered ? choices : 0))
      throw std::invalid_argument(fmt::format(
          "resumed trial {} has steering choice {} where this run's ego has {} (a trials file of "
          "another dataset or ego)",
          t.index, t.steering,
          steered ? fmt::format("choices 0..{}", choices - 1) : std::string("none")));
    if ((k == 0 || k == resumed / 2 || k == resumed - 1) &&
        !same_record(t, simulate_trial(t.index)))
      throw std::invalid_argument(fmt::format(
          "resumed trial {} simulated again differs from its record (other profiles, safety "
          "buffer or contender options)",
          t.index));
    r.trials[i] = t;
    finished[i] = 1;
  }
  std::atomic<std::int64_t> simulated{0};  // runs of this call: a run is simulated if it completes
  const bool stop = detail::for_each_item(
      n, o.threads, finished, progress,
      [&](std::int64_t i) {
        r.trials[std::size_t(i)] = simulate_trial(i);
        simulated += r.trials[std::size_t(i)].completing_runs;
      },
      ranks);
  std::int64_t simulated_runs = simulated;
  if (detail::distributed(ranks)) {
    detail::gather_items(
        ranks, n, finished,
        [&](detail::RecordWriter& w, std::int64_t i) { w.field(r.trials[std::size_t(i)]); },
        [&](detail::RecordReader& rd) {
          Trial t = rd.record<Trial>();
          const std::int64_t i = t.index;
          r.trials[std::size_t(i)] = std::move(t);
          return i;
        });
    std::vector<std::int64_t> runs{simulated_runs};
    ranks->sum_all(runs);
    simulated_runs = runs[0];
  }
  if (stop) {
    std::vector<Trial> kept;
    for (std::int64_t i = 0; i < n; ++i)
      if (finished[std::size_t(i)]) kept.push_back(std::move(r.trials[std::size_t(i)]));
    r.trials = std::move(kept);
  }
  VerifySummary& s = r.summary;
  s.dataset = std::string(to_string(o.dataset));
  s.maneuver = std::string(M::title);
  s.interrupted = stop;
  s.trials = std::int64_t(r.trials.size());
  for (const Trial& t : r.trials) {
    ++s.counts[std::size_t(t.classify())];
    s.completing += t.completing_runs > 0;
    if (t.classify() == TrialClass::FalseNegative) {
      s.false_negative_mean += t.zone_value;
      s.false_negative_max = std::max(s.false_negative_max, t.zone_value);
      s.face_false_negatives += t.at_box_face;
      s.leaving_false_negatives += t.leaves_box();
      if (!t.leaves_box())
        s.inside_false_negative_max = std::max(s.inside_false_negative_max, t.zone_value);
    }
  }
  s.runs = simulated_runs;
  if (const auto fn = s.counts[std::size_t(TrialClass::FalseNegative)]) s.false_negative_mean /= fn;
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

}  // namespace

std::array<int, 2> position_axes(const ManeuverSpec& maneuver) {
  return std::visit(
      [](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        using Joint = typename M::Joint;
        std::array<int, 2> out{-1, -1};
        int found = 0;
        for (int k = 0; k < Joint::dimension; ++k) {
          const bool ego =
              std::find(Joint::ego_axes.begin(), Joint::ego_axes.end(), k) != Joint::ego_axes.end();
          if (M::axes[std::size_t(k)].role == AxisRole::Free && !ego && found < 2)
            out[std::size_t(found++)] = k;
        }
        if (found != 2) throw std::logic_error("a joint model without two position axes");
        return out;
      },
      maneuver);
}

VerifyResult verify_zone(const Zone& zone, const VerifyOptions& options,
                         const VerificationProgress& progress, const std::vector<Trial>& finished,
                         SlabComm* ranks) {
  options.validate();
  const auto start = Clock::now();  // the checker's model included
  return detail::visit_checker(zone, options.dataset, options.safety_buffer, [&](const auto& c) {
    return verify_maneuver(c, options, progress, finished, start, ranks);
  });
}

WorldRun verify_run(const Zone& zone, const VerifyOptions& options,
                    const std::vector<double>& state, int profile, int steering) {
  options.validate();
  return detail::visit_checker(zone, options.dataset, options.safety_buffer, [&](const auto& c) {
    const std::vector<double> profiles = run_profiles(c.maneuver, c.scenario, options);
    if (profile < 0 || profile >= int(profiles.size()))
      throw std::invalid_argument(
          fmt::format("profile {} of {} profiles does not exist", profile, profiles.size()));
    const int choices = int(ego_steerings(c).size());
    if (steering < -1 || steering >= choices)
      throw std::invalid_argument(fmt::format(
          "steering choice {} does not exist (the ego has {})", steering,
          choices ? fmt::format("choices 0..{}", choices - 1) : std::string("none but -1")));
    const auto run = simulate_run(c, options, c.to_state(state), profiles[std::size_t(profile)],
                                  std::max(0, steering));
    return c.world_run(run.trajectory, run.value);
  });
}

std::string VerifySummary::report() const {
  const double n = trials > 0 ? double(trials) : 1.0;
  auto pct = [&](TrialClass c) { return 100.0 * double(counts[std::size_t(c)]) / n; };
  std::string out =
      fmt::format("{} {}: {} trials ({} runs) in {:.1f} s, {:.1f} trials/s{}\n", maneuver, dataset,
                  trials, runs, seconds, seconds > 0 ? double(trials) / seconds : 0.0,
                  interrupted ? " (interrupted)" : "");
  out += fmt::format("  {} trials ({:.1f} %) have a run whose ego completes the maneuver\n",
                     completing, 100.0 * double(completing) / n);
  if (verified_nothing())
    out +=
        "  nothing is verified: with no run whose ego completes the maneuver none was "
        "simulated (other profiles?)\n";
  out += fmt::format("  TP {:.1f} %  TN {:.1f} %  FP {:.1f} %  FN {:.2f} % ({} false negatives",
                     pct(TrialClass::TruePositive), pct(TrialClass::TrueNegative),
                     pct(TrialClass::FalsePositive), pct(TrialClass::FalseNegative),
                     counts[std::size_t(TrialClass::FalseNegative)]);
  if (counts[std::size_t(TrialClass::FalseNegative)] > 0)
    out += fmt::format(
        ", zone value mean {:.2f}, max {:.2f}; {} within a cell of a box face, {} whose run "
        "leaves the box, the largest value of the others {:.2f}",
        false_negative_mean, false_negative_max, face_false_negatives, leaving_false_negatives,
        inside_false_negative_max);
  out +=
      ")\n  the paper: lane change 12.4 / 59.5 / 18.1 / 0.0 %, turn 8.8 / 75.1 / 15.9 / 0.2 % "
      "(false negatives at zone values 0.34 mean, 1.34 max)\n";
  return out;
}

}  // namespace hjzones
