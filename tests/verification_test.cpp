// The verification instruments against independent truths: the joint simulation against
// closed-form motion (straight lines, the rail's circle, constant acceleration into the speed
// bound), the trajectory value's completion levels against their definition evaluated by brute
// force, an adversary that provably can collide (and one that cannot), and counterexamples
// found on a zone whose value was raised everywhere, re-simulated here by a separate world-frame
// integrator.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bicycle.hpp"
#include "hjzones/calibration.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/simulation.hpp"
#include "hjzones/trial_lattice.hpp"
#include "hjzones/verification.hpp"

namespace hjzones {
namespace {

using maneuvers::LaneChange;
using maneuvers::Turn;
using systems::JointInputs;
using systems::VehicleLimits;
using test_fixtures::Bicycle;
using test_fixtures::step;
constexpr double pi = std::numbers::pi;

auto no_stop = [](int, const auto&) { return false; };

TEST(JointSimulation, StraightLinesAtConstantSpeedAreExact) {
  const systems::LaneFrameJoint joint;
  const std::array<double, 7> z0{30, 0, 3.6, 0, pi, 10, 5};  // oncoming in the next lane
  const auto tr = simulate_joint(
      joint, z0, 200, 0.01, [](int, const auto&) { return JointInputs<double>{}; }, no_stop);
  ASSERT_EQ(tr.states.size(), 201u);
  const auto& z = tr.states.back();
  EXPECT_NEAR(z[0], 30 - (10 + 5) * 2.0, 1e-9);  // closing at 15 m/s for 2 s
  EXPECT_NEAR(z[1], 0, 1e-12);
  EXPECT_NEAR(z[2], 3.6, 1e-9);
  EXPECT_NEAR(z[5], 10, 1e-12);
}

TEST(JointSimulation, TheRailIsACircle) {
  const VehicleLimits lim{.speed_max = 10};
  const double R = 20, v = 8;
  const systems::RailJoint joint(lim, lim, R, 1);
  // A parked contender at (5, 30) from the rail's start; the ego drives the left rail.
  const std::array<double, 6> z0{5, 30, 0, 0, v, 0};
  const auto tr = simulate_joint(
      joint, z0, 300, 0.01, [](int, const auto&) { return JointInputs<double>{}; }, no_stop);
  for (std::size_t k = 0; k < tr.states.size(); k += 50) {
    const double psi = v * 0.01 * double(k) / R;
    const auto& z = tr.states[k];
    EXPECT_NEAR(z[2], psi, 1e-12);
    EXPECT_NEAR(z[0], 5 - R * std::sin(psi), 1e-8) << k;  // ego at R (sin psi, 1 - cos psi)
    EXPECT_NEAR(z[1], 30 - R * (1 - std::cos(psi)), 1e-8) << k;
  }
}

TEST(JointSimulation, ConstantAccelerationSaturatesAtTheSpeedBound) {
  const systems::LaneFrameJoint joint;  // speed_max 15
  const std::array<double, 7> z0{100, 0, 0, 0, 0, 10, 0};
  const auto tr = simulate_joint(
      joint, z0, 300, 0.01,
      [](int, const auto&) {
        return JointInputs<double>{{3, 0}, {0, 0}};
      },
      no_stop);
  double worst = 0;
  for (std::size_t k = 0; k < tr.states.size(); ++k) {
    const double t = 0.01 * double(k), ts = 5.0 / 3;  // 10 -> 15 m/s takes 5/3 s
    const double v = std::min(15.0, 10 + 3 * t);
    const double x = t <= ts ? 10 * t + 1.5 * t * t : 10 * ts + 1.5 * ts * ts + 15 * (t - ts);
    EXPECT_LE(tr.states[k][5], 15.0 + 1e-12);
    worst = std::max(worst, std::abs(tr.states[k][5] - v));
    EXPECT_NEAR(tr.states[k][0], 100 - x, 2e-3) << t;
  }
  EXPECT_LT(worst, 0.03 + 1e-9);  // one step of 3 m/s^2 at the kink
  EXPECT_DOUBLE_EQ(tr.states.back()[5], 15.0);
}

// The counterexample on scenarios/turn90_demo.toml, re-simulated: constant inputs a_E =
// 0, a_C = -3 m/s^2, delta_C = -0.3 rad from (x_R 20, y_R 0, psi_E 0, psi_C pi, v_E 8, v_C 8)
// bring the centres within 0.01 m at t = 1.66 s, and the ego completes its turn by 4 s.
TEST(JointSimulation, ReproducesTheTurnDemoCounterexample) {
  const Scenario sc = load_scenario(HJZONES_SCENARIO_DIR "/turn90_demo.toml");
  const auto m = std::get<Turn>(sc.maneuver).model(sc.ego, sc.contender, sc.collision_radius);
  const std::array<double, 6> z0{20, 0, 0, pi, 8, 8};
  const auto tr = simulate_joint(
      m.joint, z0, 400, 0.01,
      [](int, const auto&) {
        return JointInputs<double>{{0, 0}, {-3, -0.3}};
      },
      no_stop);
  const TrajectoryValue v = trajectory_value(m, tr, sc.completion);
  EXPECT_LT(v.closest_distance, 0.02);  // sampled every 0.01 s at 16 m/s closing speed
  EXPECT_NEAR(v.closest_time, 1.66, 0.011);
  EXPECT_NEAR(tr.states.back()[2], 1.60, 0.005);  // psi_E > pi/2: the turn is complete
  // J = max(G_col, E) at the closest approach: E, the turn's completion level in metres of arc,
  // reaches R (pi/2 - 1.60) = -0.58 m by the horizon.
  EXPECT_NEAR(v.value, 20 * (pi / 2 - tr.states.back()[2]), 1e-9);
  EXPECT_LT(v.value, -0.5);
}

// E_k by its definition: the best completion time k' >= k, the constraint held on [k, k'].
struct LevelModel {
  std::vector<double> g, c;  // per sample, indexed by the state's only coordinate
  template <class T>
  T completion(const Point<T, 1>& e) const {
    return T(g[std::size_t(e.x[0])]);
  }
  template <class T>
  T constraint(const Point<T, 1>& e) const {
    return T(c[std::size_t(e.x[0])]);
  }
};

// With a path constraint p as well: p joins c on [k, k'] and is held on [0, k] besides.
struct PathLevelModel : LevelModel {
  std::vector<double> p;
  bool path_constrained() const { return true; }
  template <class T>
  T path_constraint(const Point<T, 1>& e) const {
    return T(p[std::size_t(e.x[0])]);
  }
};

TEST(TrajectoryValue, CompletionLevelsMatchTheirDefinition) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int round = 0; round < 20; ++round) {
    const int n = 12;
    PathLevelModel m;
    std::vector<std::array<double, 1>> ego;
    for (int k = 0; k < n; ++k)
      m.g.push_back(u(rng)), m.c.push_back(u(rng)), m.p.push_back(u(rng) - 0.5),
          ego.push_back({double(k)});
    for (Completion mode : {Completion::ByHorizon, Completion::AtHorizon})
      for (bool path : {false, true}) {
        const auto ego_span = std::span<const std::array<double, 1>>(ego);
        const auto e = path ? completion_levels(m, ego_span, mode)
                            : completion_levels(static_cast<const LevelModel&>(m), ego_span, mode);
        auto p = [&](int j) { return path ? m.p[std::size_t(j)] : -1e300; };
        for (int k = 0; k < n; ++k) {
          double best = std::numeric_limits<double>::infinity();
          for (int done = (mode == Completion::ByHorizon ? k : n - 1); done < n; ++done) {
            double worst = m.g[std::size_t(done)];
            for (int j = k; j <= done; ++j) worst = std::max({worst, m.c[std::size_t(j)], p(j)});
            best = std::min(best, worst);
          }
          for (int j = 0; j <= k; ++j) best = std::max(best, p(j));
          EXPECT_DOUBLE_EQ(e[std::size_t(k)], best) << round << " " << k << " " << path;
        }
      }
  }
}

// A zone file in memory: the maneuver's default scenario on a coarse grid, every value `v`.
ZoneFile raised_zone(const ManeuverSpec& m, float v) {
  ZoneFile f;
  f.scenario = default_scenario(m);
  f.header.axes = f.scenario.axes;
  f.zone.assign(std::size_t(point_count(f.scenario.axes)), v);
  f.baseline = f.zone;
  return f;
}

TEST(Adversary, CollidesHeadOnAndCannotReachFromFarAway) {
  const ZoneFile f = raised_zone(LaneChange{}, 1.0f);
  VerifyOptions o;
  o.dataset = ZoneDataset::Baseline;
  // x_R, y_E, y_C, psi_E, psi_C, v_E, v_C: oncoming in the ego's lane, 12 m ahead.
  const WorldRun close = verify_run(Zone(f), o, {12, 0, 0, 0, pi - 0.1, 8, 6}, 1);
  EXPECT_LE(close.value.baseline, 0);
  EXPECT_LT(close.value.closest_distance, f.scenario.collision_radius);
  // 90 m ahead and parked: the ego covers 30 m in 3 s at 10 m/s, the contender 13.5 m.
  const WorldRun far = verify_run(Zone(f), o, {90, 0, 0, 0, pi, 10, 0}, 1);
  EXPECT_GT(far.value.closest_distance, 90 - 30 - 13.5 - 1e-6);
  EXPECT_GT(far.value.baseline, 0);
}

// A small protocol lattice: 2 headings, one reference trajectory (the speed kept).
VerifyOptions few_trials(int trials, int ego_speeds, int contender_speeds) {
  VerifyOptions o;
  o.trials = trials;
  o.headings = 2, o.ego_speeds = ego_speeds, o.contender_speeds = contender_speeds;
  o.profiles = {3.0};  // full throttle: the ego completes the turn from every start
  return o;
}

TEST(Verify, ClassifiesAgainstTheZoneAndIsIndependentOfThreads) {
  ZoneFile f = raised_zone(Turn{}, 1.0f);
  VerifyOptions o = few_trials(24, 2, 1);
  o.dataset = ZoneDataset::Baseline;
  o.threads = 1;
  const VerifyResult one = verify_zone(Zone(f), o);
  o.threads = 2;
  const VerifyResult two = verify_zone(Zone(f), o);
  ASSERT_EQ(one.trials.size(), 24u);
  ASSERT_EQ(two.trials.size(), 24u);
  for (std::size_t i = 0; i < one.trials.size(); ++i) {
    EXPECT_EQ(one.trials[i].state, two.trials[i].state);
    EXPECT_EQ(one.trials[i].value, two.trials[i].value);
    EXPECT_EQ(one.trials[i].profile, two.trials[i].profile);
    // Nothing is inside a zone of value +1: every collision is a false negative.
    EXPECT_EQ(one.trials[i].classify(),
              one.trials[i].observed ? TrialClass::FalseNegative : TrialClass::TrueNegative);
    EXPECT_EQ(one.trials[i].state[2], 0.0);  // psi_E: the maneuver's start
  }
  const auto& s = one.summary;
  EXPECT_EQ(s.counts[0] + s.counts[1] + s.counts[2] + s.counts[3], 24);
  EXPECT_GT(s.counts[std::size_t(TrialClass::FalseNegative)], 0);  // some start within reach
  EXPECT_DOUBLE_EQ(s.false_negative_max, 1.0);
}

// A false negative whose run leaves the modelling box before the collision names the axis it
// first leaves by (its world run, read back into lane-frame coordinates, goes past that face);
// one that stays inside does not, and only those count towards the largest value that a margin
// must cover, a state next to a face included.
TEST(Verify, NamesTheAxisARunLeavesTheBoxByAndCountsTheOthers) {
  const ZoneFile f = raised_zone(LaneChange{}, 0.5f);
  const VerifyOptions o = few_trials(96, 2, 2);
  const VerifyResult r = verify_zone(Zone(f), o);
  std::int64_t leaving = 0, inside = 0, inside_at_face = 0;
  for (const Trial& t : r.trials) {
    if (t.classify() != TrialClass::FalseNegative) {
      EXPECT_FALSE(t.leaves_box()) << t.index;
      continue;
    }
    const WorldRun run = verify_run(Zone(f), o, t.state, t.profile);
    // How far each free axis (x_R, y_E, y_C, psi_E) goes past the box up to the collision.
    std::array<double, 4> beyond;
    beyond.fill(-1e9);
    for (std::size_t k = 0; k < run.ego.size() && double(k) * run.step <= run.value.hit_time; ++k) {
      const Pose& e = run.ego[k];
      const Pose& c = run.contender[k];
      const double z[] = {c.x - e.x, e.y, c.y, e.heading};
      for (std::size_t a = 0; a < 4; ++a) {
        const Axis& x = f.header.axes[a];
        beyond[a] = std::max({beyond[a], x.lower - z[a], z[a] - x.upper});
      }
    }
    if (t.leaves_box()) {
      ++leaving;
      EXPECT_GT(beyond[std::size_t(t.leaving_axis)], -0.05) << t.index;
    } else {
      ++inside;
      inside_at_face += t.at_box_face;
      EXPECT_LT(*std::max_element(beyond.begin(), beyond.end()), 0.05) << t.index;
    }
  }
  EXPECT_GT(leaving, 0);
  EXPECT_GT(inside_at_face, 0);  // the case a face no longer excuses was drawn
  EXPECT_EQ(r.summary.leaving_false_negatives, leaving);
  EXPECT_DOUBLE_EQ(r.summary.inside_false_negative_max, inside > 0 ? 0.5 : 0.0);
}

// The lane change's baseline is solved on y_R = y_C - y_E (it has no lane, baseline_model.hpp):
// its box is x_R and y_R's range [lower_C - upper_E, upper_C - lower_E], and a run beyond the box's
// y_E or y_C bounds but within that range is modelled, so a collision there is a miss, not the
// box's.
TEST(Verify, AReducedBaselineIsCutOffOnlyByItsReducedBox) {
  const ZoneFile f = raised_zone(LaneChange{}, 0.5f);
  VerifyOptions o = few_trials(96, 2, 2);
  o.dataset = ZoneDataset::Baseline;
  const Zone zone(f);
  const VerifyResult r = verify_zone(zone, o);
  const std::vector<Axis>& ax = f.header.axes;  // x_R, y_E, y_C, psi_E, psi_C, v_E, v_C
  auto last = [&](int k) { return ax[std::size_t(k)].coordinate(ax[std::size_t(k)].points - 1); };
  const double y_R_lower = ax[2].lower - last(1), y_R_upper = last(2) - ax[1].lower;
  std::int64_t leaving = 0, beyond_the_lateral_bounds = 0;
  for (const Trial& t : r.trials) {
    if (t.classify() != TrialClass::FalseNegative) continue;
    const WorldRun run = verify_run(zone, o, t.state, t.profile, t.steering);
    double beyond_box = -1e9, beyond_lateral = -1e9;  // how far past each, up to the collision
    for (std::size_t k = 0; k < run.ego.size() && double(k) * run.step <= run.value.hit_time; ++k) {
      const Pose& e = run.ego[k];
      const Pose& c = run.contender[k];
      const double x_R = c.x - e.x, y_R = c.y - e.y;
      beyond_box = std::max(
          {beyond_box, ax[0].lower - x_R, x_R - last(0), y_R_lower - y_R, y_R - y_R_upper});
      beyond_lateral = std::max(
          {beyond_lateral, ax[1].lower - e.y, e.y - last(1), ax[2].lower - c.y, c.y - last(2)});
    }
    if (t.leaves_box()) {
      ++leaving;
      EXPECT_GT(beyond_box, -0.05) << t.index;
    } else {
      EXPECT_LT(beyond_box, 0.05) << t.index;
      beyond_the_lateral_bounds += beyond_lateral > 0.05;
    }
  }
  EXPECT_GT(leaving, 0);
  EXPECT_GT(beyond_the_lateral_bounds, 0);  // the runs the zone's box would have cut off
  EXPECT_EQ(r.summary.leaving_false_negatives, leaving);
}

TEST(Verify, AnInterruptedRunResumedFromItsCsvEqualsAnUninterruptedOne) {
  ZoneFile f = raised_zone(Turn{}, 1.0f);
  f.zone.assign(f.zone.size(), 1.25f);  // the datasets differ, as a zone and its baseline do
  VerifyOptions o = few_trials(16, 1, 1);
  o.dataset = ZoneDataset::Baseline;
  o.threads = 1;
  const VerifyResult full = verify_zone(Zone(f), o);
  const VerifyResult part =
      verify_zone(Zone(f), o, [](std::int64_t done, std::int64_t) { return done < 5; });
  ASSERT_TRUE(part.summary.interrupted);
  ASSERT_GE(part.trials.size(), 5u);
  ASSERT_LT(part.trials.size(), 16u);
  const std::string csv = ::testing::TempDir() + "/hjzones_trials.csv";
  write_trials_csv(csv, part);
  const std::vector<Trial> back = read_trials_csv(csv, part.axis_names);
  ASSERT_EQ(back.size(), part.trials.size());
  const VerifyResult resumed = verify_zone(Zone(f), o, {}, back);
  ASSERT_EQ(resumed.trials.size(), full.trials.size());
  for (std::size_t i = 0; i < full.trials.size(); ++i) {
    EXPECT_EQ(resumed.trials[i].state, full.trials[i].state);
    EXPECT_EQ(resumed.trials[i].value, full.trials[i].value);
    EXPECT_EQ(resumed.trials[i].zone_value, full.trials[i].zone_value);
    EXPECT_EQ(resumed.trials[i].closest_time, full.trials[i].closest_time);
    EXPECT_EQ(resumed.trials[i].leaving_axis, full.trials[i].leaving_axis);
  }
  EXPECT_EQ(resumed.summary.counts, full.summary.counts);
  // Trials of another lattice, dataset, zone or profiles are refused (the last by simulating
  // resumed trials again).
  VerifyOptions other = o;
  other.seed = 2;
  EXPECT_THROW(verify_zone(Zone(f), other, {}, back), std::invalid_argument);
  other = o;
  other.dataset = ZoneDataset::Zone;
  EXPECT_THROW(verify_zone(Zone(f), other, {}, back), std::invalid_argument);
  EXPECT_THROW(verify_zone(Zone(raised_zone(Turn{}, 1.5f)), o, {}, back), std::invalid_argument);
  other = o;
  other.profiles = {full.profiles.back() * 0.5};
  EXPECT_THROW(verify_zone(Zone(f), other, {}, back), std::invalid_argument);
  std::remove(csv.c_str());
}

// Whether searched state s lies within one cell of a face of axis a of f's grid.
enum class Face { Lower, Upper };
bool near_face(const ZoneFile& f, const SearchedState& s, int a, Face face) {
  const Axis& x = f.header.axes[std::size_t(a)];
  const double v = s.state[std::size_t(a)], cell = x.spacing() * (1 - 1e-9);
  return face == Face::Lower ? v - x.lower < cell : x.coordinate(x.points - 1) - v < cell;
}

// A short search: 12 states near the boundary of a zone raised to 0.5.
FalsifyOptions few_states() {
  FalsifyOptions o;
  o.states = 12;
  o.band = 1.0;
  o.random_share = 0;
  o.search.evaluations = 400;
  o.threads = 2;
  return o;
}

TEST(Falsify, FindsCounterexamplesOnARaisedZoneThatReallyCollideAndComplete) {
  const ZoneFile f = raised_zone(LaneChange{}, 0.5f);
  const FalsifyResult r = falsify_zone(Zone(f), few_states());
  ASSERT_EQ(r.searched.size(), 12u);
  ASSERT_GE(r.counterexamples.size(), 1u);
  const Scenario& sc = f.scenario;
  const double y_des = std::get<LaneChange>(sc.maneuver).target_lane;
  const double dy = std::get<LaneChange>(sc.maneuver).lane_tolerance;
  for (const Counterexample& c : r.counterexamples) {
    EXPECT_TRUE(r.searched[std::size_t(c.searched)].counterexample);
    EXPECT_EQ(r.searched[std::size_t(c.searched)].index, c.index);
    EXPECT_DOUBLE_EQ(c.zone_value, 0.5);
    // x_R, y_E, y_C, psi_E, psi_C, v_E, v_C
    Bicycle e{0, c.state[1], c.state[3], c.state[5]};
    Bicycle k{c.state[0], c.state[2], c.state[4], c.state[6]};
    const double h = 0.001;
    const int steps = int(std::lround(sc.horizon / h));
    double hit = -1, completed_after_hit = false;
    double closest = 1e9;
    // How far the joint state goes past the box along the axis the search says it leaves by.
    double beyond = -1e9;
    for (int n = 0; n <= steps; ++n) {
      const double d = std::hypot(k.x - e.x, k.y - e.y);
      closest = std::min(closest, d);
      if (c.leaves_box() && hit < 0) {
        const double z[] = {k.x - e.x, e.y, k.y, e.psi, k.psi, e.v, k.v};
        const Axis& a = f.header.axes[std::size_t(c.leaving_axis)];
        beyond = std::max({beyond, a.lower - z[c.leaving_axis], z[c.leaving_axis] - a.upper});
      }
      if (hit < 0 && d <= sc.collision_radius + 0.02) hit = n * h;
      if (hit >= 0 && std::abs(e.y - y_des) <= dy + 0.02) completed_after_hit = true;
      if (n == steps) break;
      const auto& in = c.inputs[std::size_t(
          std::min<int>(int(c.inputs.size()) - 1, int(n * h / c.piece_seconds)))];
      e = step(e, in[0], in[1], sc.ego, h);
      k = step(k, in[2], in[3], sc.contender, h);
    }
    EXPECT_GE(hit, 0) << "state " << c.index << " closest " << closest;
    EXPECT_TRUE(completed_after_hit) << "state " << c.index;
    EXPECT_LE(c.value.value, 0);
    EXPECT_EQ(c.leaves_box(), c.leaving_axis >= 0);
    if (c.leaves_box()) {
      EXPECT_GT(beyond, -0.05) << "state " << c.index;  // to the integrators' difference
    }
  }
  std::int64_t by_axis = 0;
  for (const auto& [axis, count] : r.summary.leaving_by_axis) by_axis += count;
  EXPECT_EQ(by_axis, r.summary.leaving_counterexamples);
}

// With a heading limit at the psi_E bounds: every counterexample's ego keeps |psi_E| within it up
// to the collision (re-simulated), and a state counts as at a box face only along x_R, y_E, y_C,
// the psi_E faces being the maneuver's own limit.
TEST(Falsify, HeadingLimitHoldsOnCounterexamplesAndItsFacesAreNotBoxFaces) {
  LaneChange lc;
  lc.heading_limit = 0.6;  // the default psi_E axis's bounds
  const ZoneFile f = raised_zone(lc, 0.5f);
  const FalsifyResult r = falsify_zone(Zone(f), few_states());
  ASSERT_GE(r.counterexamples.size(), 1u);
  const Scenario& sc = f.scenario;
  for (const Counterexample& c : r.counterexamples) {
    Bicycle e{0, c.state[1], c.state[3], c.state[5]};
    Bicycle k{c.state[0], c.state[2], c.state[4], c.state[6]};
    const double h = 0.001;
    double widest = std::abs(e.psi);
    for (int n = 0; n * h < c.value.hit_time; ++n) {
      const auto& in = c.inputs[std::size_t(
          std::min<int>(int(c.inputs.size()) - 1, int(n * h / c.piece_seconds)))];
      e = step(e, in[0], in[1], sc.ego, h);
      k = step(k, in[2], in[3], sc.contender, h);
      widest = std::max(widest, std::abs(e.psi));
    }
    EXPECT_LE(widest, 0.6 + 0.01) << "state " << c.index;  // to the integrators' difference
    EXPECT_NE(c.leaving_axis, 3) << "state " << c.index;
  }
  bool psi_face_seen = false;
  for (const SearchedState& s : r.searched) {
    bool face = false;
    for (int a : {0, 1, 2})
      face = face || near_face(f, s, a, Face::Lower) || near_face(f, s, a, Face::Upper);
    psi_face_seen =
        psi_face_seen || near_face(f, s, 3, Face::Lower) || near_face(f, s, 3, Face::Upper);
    EXPECT_EQ(s.at_box_face, face) << "state " << s.index;
  }
  EXPECT_TRUE(psi_face_seen);  // the case that differs from a box face was drawn
}

// With the rail's end at the psi_E axis's far bound: every counterexample's ego, re-simulated
// along its rail (a bicycle at the rail's steering), has not passed the end at the collision;
// the psi_E face there is not a box face, the near one still is.
TEST(Falsify, RailEndHoldsOnCounterexamplesAndItsFaceIsNotABoxFace) {
  Turn turn;
  turn.rail_end = 2.4;  // the default psi_E axis's upper bound
  const ZoneFile f = raised_zone(turn, 0.5f);
  FalsifyOptions o = few_states();
  o.states = 24;
  const FalsifyResult r = falsify_zone(Zone(f), o);
  ASSERT_GE(r.counterexamples.size(), 1u);
  const Scenario& sc = f.scenario;
  for (const Counterexample& c : r.counterexamples) {
    Bicycle e{0, 0, c.state[2], c.state[4]};  // x_R, y_R, psi_E, psi_C, v_E, v_C
    const double h = 0.001;
    for (int n = 0; n * h < c.value.hit_time; ++n) {
      const auto& in = c.inputs[std::size_t(
          std::min<int>(int(c.inputs.size()) - 1, int(n * h / c.piece_seconds)))];
      e = step(e, in[0], in[1], sc.ego, h);
    }
    EXPECT_LE(e.psi, 2.4 + 0.01) << "state " << c.index;  // to the integrators' difference
    EXPECT_NE(c.leaving_axis, 2) << "state " << c.index;
  }
  bool end_seen = false;
  for (const SearchedState& s : r.searched) {
    const bool face = near_face(f, s, 0, Face::Lower) || near_face(f, s, 0, Face::Upper) ||
                      near_face(f, s, 1, Face::Lower) || near_face(f, s, 1, Face::Upper) ||
                      near_face(f, s, 2, Face::Lower);
    end_seen = end_seen || near_face(f, s, 2, Face::Upper);
    EXPECT_EQ(s.at_box_face, face) << "state " << s.index;
  }
  EXPECT_TRUE(end_seen);  // the case that differs from a box face was drawn
}

// Both instruments on a few states only: a round takes a fraction of a second.
CalibrationOptions small_calibration() {
  CalibrationOptions o;
  o.verify = few_trials(16, 1, 1);
  o.falsify.states = 6;
  o.confirm_states = 9;
  o.falsify.random_share = 0;
  o.falsify.search.evaluations = 200;
  o.step = 0.25;
  return o;
}

// A zone raised to 0.5 everywhere (empty) misses every collision at value 0.5 (interpolated, so to
// rounding): the calibrated margin is the next step at or above it, after which the zone is the
// whole grid and nothing is missed; the file written holds V - margin and says so.
TEST(Calibration, FindsTheMarginOfAUniformlyRaisedZoneAndWritesIt) {
  const ZoneFile f = raised_zone(Turn{}, 0.5f);
  const CalibrationOptions o = small_calibration();
  const CalibrationSummary s = calibrate_zone(f, o);
  ASSERT_EQ(s.rounds.size(), 2u) << s.report();
  EXPECT_FALSE(s.rounds[0].fit.clean());
  EXPECT_NEAR(s.rounds[0].fit.largest_miss(), 0.5, 1e-12);
  EXPECT_TRUE(s.found);
  EXPECT_GE(s.margin, s.rounds[0].fit.largest_miss());
  EXPECT_LE(s.margin, 0.75);
  EXPECT_DOUBLE_EQ(std::fmod(s.margin, 0.25), 0.0);
  EXPECT_DOUBLE_EQ(s.rounds[1].zone_fraction, 1.0);
  EXPECT_TRUE(s.confirmed()) << s.report();
  EXPECT_EQ(s.confirm.seed, 2u);

  const std::string path = ::testing::TempDir() + "/hjzones_calibrated.h5";
  ZoneFile in = f;
  in.header.attributes = {{zone_file::scenario_attribute, "[scenario]\nmaneuver = \"turn\"\n"},
                          {zone_file::maneuver_attribute, "turn"}};
  write_calibrated_zone_file(path, in, ZoneDataset::Zone, {s.margin}, s.report());
  const ZoneFile back = read_zone_file(path);
  EXPECT_DOUBLE_EQ(back.value_margin.uniform, s.margin);
  EXPECT_DOUBLE_EQ(back.baseline_value_margin.uniform, 0.0);
  // One margin: the file's stored scenario, given a [collision] table, computes this zone.
  EXPECT_DOUBLE_EQ(back.scenario.value_margin, s.margin);
  EXPECT_DOUBLE_EQ(back.scenario.baseline_margin().uniform, 0.0);
  for (float v : back.zone) ASSERT_EQ(v, float(0.5 - s.margin));
  for (float v : back.baseline) ASSERT_EQ(v, 0.5f);  // it has a margin of its own
  EXPECT_EQ(back.header.attributes.at(zone_file::calibration_attribute),
            "zone dataset: " + s.report());
  // The volumes as stored (the zone the whole grid) and without the margins (empty, the solve's).
  const ZoneFileVolume volume = read_zone_volume(path);
  EXPECT_DOUBLE_EQ(volume.value_margin.uniform, s.margin);
  EXPECT_DOUBLE_EQ(volume.zone, 1.0);
  EXPECT_DOUBLE_EQ(volume.baseline, 0.0);
  EXPECT_DOUBLE_EQ(volume.zone_raw, 0.0);
  EXPECT_DOUBLE_EQ(volume.baseline_raw, 0.0);
  // Calibrated further: the margins add up, the reports are both kept.
  const std::string again = ::testing::TempDir() + "/hjzones_calibrated_again.h5";
  write_calibrated_zone_file(again, back, ZoneDataset::Zone, {0.5}, "second");
  const ZoneFile twice = read_zone_file(again);
  EXPECT_DOUBLE_EQ(twice.value_margin.uniform, s.margin + 0.5);
  EXPECT_DOUBLE_EQ(twice.scenario.value_margin, s.margin + 0.5);
  for (float v : twice.zone) ASSERT_EQ(v, float(double(float(0.5 - s.margin)) - 0.5));
  EXPECT_EQ(twice.header.attributes.at(zone_file::calibration_attribute),
            "zone dataset: " + s.report() + "\nthen, calibrated further:\nzone dataset: second");
  std::remove(again.c_str());

  // The baseline calibrated on its own: a margin of the same bounds (it is raised alike), the zone
  // kept as calibrated above; the rounds' fraction is the baseline's.
  CalibrationOptions ob = o;
  ob.dataset = ZoneDataset::Baseline;
  const CalibrationSummary sb = calibrate_zone(back, ob);
  ASSERT_TRUE(sb.confirmed()) << sb.report();
  EXPECT_GE(sb.margin, 0.5);
  EXPECT_LE(sb.margin, 0.75);
  EXPECT_DOUBLE_EQ(sb.rounds[0].zone_fraction, 0.0);
  const std::string both = ::testing::TempDir() + "/hjzones_calibrated_both.h5";
  write_calibrated_zone_file(both, back, ZoneDataset::Baseline, {sb.margin}, sb.report());
  const ZoneFile b = read_zone_file(both);
  EXPECT_DOUBLE_EQ(b.value_margin.uniform, s.margin);
  EXPECT_DOUBLE_EQ(b.baseline_value_margin.uniform, sb.margin);
  EXPECT_DOUBLE_EQ(b.scenario.value_margin, s.margin);
  EXPECT_DOUBLE_EQ(b.scenario.baseline_margin().uniform, sb.margin);
  EXPECT_EQ(b.zone, back.zone);
  for (float v : b.baseline) ASSERT_EQ(v, float(0.5 - sb.margin));
  const ZoneFileVolume vb = read_zone_volume(both);
  EXPECT_DOUBLE_EQ(vb.baseline, 1.0);
  EXPECT_DOUBLE_EQ(vb.baseline_raw, 0.0);
  std::remove(both.c_str());
  std::remove(path.c_str());
  ZoneFile no_baseline = f;
  no_baseline.baseline.clear();
  EXPECT_THROW(calibrate_zone(no_baseline, ob), std::invalid_argument);

  CalibrationOptions bad = o;
  bad.confirm_seed = bad.fit_seed;
  EXPECT_THROW(
      {
        try {
          calibrate_zone(f, bad);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("confirm_seed"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  bad = o;
  bad.confirm_states = 0;
  try {
    calibrate_zone(f, bad);
    ADD_FAILURE() << "confirm_states = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CalibrationOptions.confirm_states"), std::string::npos)
        << e.what();
  }
}

// A local margin's growth held fixed: the rounds find its uniform part, which the growth only
// lowers (every miss of the uniform calibration lies some metres out); the file holds
// V - (a + b c(z)) at each node and both parts as attributes.
TEST(Calibration, FindsTheUniformPartOfALocalMargin) {
  const ZoneFile f = raised_zone(Turn{}, 0.5f);
  CalibrationOptions o = small_calibration();
  const CalibrationSummary uniform = calibrate_zone(f, o);
  o.per_clearance = 0.01;
  const CalibrationSummary s = calibrate_zone(f, o);
  ASSERT_TRUE(s.confirmed()) << s.report();
  EXPECT_LE(s.margin, uniform.margin);

  const std::string path = ::testing::TempDir() + "/hjzones_calibrated_local.h5";
  ZoneFile in = f;
  in.header.attributes = {{zone_file::scenario_attribute, "[scenario]\nmaneuver = \"turn\"\n"},
                          {zone_file::maneuver_attribute, "turn"}};
  write_calibrated_zone_file(path, in, ZoneDataset::Zone, {s.margin, o.per_clearance}, s.report());
  const ZoneFile back = read_zone_file(path);
  EXPECT_EQ(back.value_margin, (ValueMargin{s.margin, 0.01}));
  EXPECT_EQ(back.scenario.zone_margin(), (ValueMargin{s.margin, 0.01}));
  EXPECT_EQ(back.baseline_value_margin, ValueMargin{});
  const std::vector<Axis>& axes = f.scenario.axes;
  const std::vector<std::int64_t> stride = row_major_strides(axes);
  for (std::size_t n = 0; n < back.zone.size(); n += 997) {  // a sample of the 1.7 M nodes
    std::vector<double> z;
    for (std::size_t k = 0; k < axes.size(); ++k)
      z.push_back(axes[k].coordinate(int(std::int64_t(n) / stride[k] % axes[k].points)));
    const double c = std::max(0.0, std::hypot(z[0], z[1]) - f.scenario.collision_radius);
    ASSERT_EQ(back.zone[n], float(0.5 - (s.margin + 0.01 * c))) << n;
  }
  std::remove(path.c_str());
  o.per_clearance = 2;
  try {
    calibrate_zone(f, o);
    ADD_FAILURE() << "per_clearance = 2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CalibrationOptions.per_clearance"), std::string::npos)
        << e.what();
  }
}

// A complete zone: inside up to 70 m ahead, outside from 75 m, where the vehicles (at most 10
// m/s each) cannot close to the collision radius within the 3 s horizon. The first round is clean
// at 0 m, and the confirmation searches its own number of states, outside the zone; clean, the
// report bounds the miss rates by the rule of three.
TEST(Calibration, ConfirmsACompleteZoneOnItsOwnNumberOfSearchedStates) {
  ZoneFile f = raised_zone(LaneChange{}, -1.0f);
  const Axis& x = f.scenario.axes[0];
  ASSERT_EQ(x.name, "x_R");
  const std::int64_t plane = row_major_strides(f.scenario.axes)[0];
  for (std::size_t n = 0; n < f.zone.size(); ++n)
    if (x.coordinate(int(std::int64_t(n) / plane)) >= 72.5) f.zone[n] = 1.0f;
  const CalibrationOptions o = small_calibration();
  const CalibrationSummary s = calibrate_zone(f, o);
  ASSERT_TRUE(s.confirmed()) << s.report();
  ASSERT_EQ(s.rounds.size(), 1u);
  EXPECT_EQ(s.margin, 0.0);
  EXPECT_EQ(s.rounds[0].fit.states, o.falsify.states);
  EXPECT_EQ(s.confirm.states, o.confirm_states);
  EXPECT_NE(s.report().find("per trial, 3.3e-01 per searched state)"), std::string::npos)
      << s.report();
}

// An interrupted calibration keeps its finished rounds (in the rounds file) and, resumed from
// them, ends where an uninterrupted one does; rounds of another zone or options are refused.
TEST(Calibration, ResumesFromTheFinishedRounds) {
  const ZoneFile f = raised_zone(Turn{}, 0.5f);
  const CalibrationOptions o = small_calibration();
  const CalibrationSummary whole = calibrate_zone(f, o);
  ASSERT_TRUE(whole.confirmed()) << whole.report();

  // Stopped as soon as the first round is done: the second round is dropped.
  CalibrationHooks stop;
  std::vector<CalibrationRound> kept;
  stop.round_finished = [&](const CalibrationRound& r) { kept.push_back(r); };
  stop.keep_going = [&] { return kept.empty(); };
  const CalibrationSummary cut = calibrate_zone(f, o, stop);
  EXPECT_TRUE(cut.interrupted);
  EXPECT_FALSE(cut.confirmed());
  ASSERT_EQ(cut.rounds.size(), 1u);
  ASSERT_EQ(kept.size(), 1u);

  const std::string path = ::testing::TempDir() + "/hjzones_calibration.rounds.csv";
  const std::string identity = calibration_identity("zone.h5", o);
  write_calibration_rounds(path, identity, kept);
  CalibrationHooks resume;
  resume.finished = read_calibration_rounds(path, identity);
  ASSERT_EQ(resume.finished.size(), 1u);
  EXPECT_EQ(resume.finished[0].margin, kept[0].margin);
  EXPECT_EQ(resume.finished[0].zone_fraction, kept[0].zone_fraction);
  EXPECT_EQ(resume.finished[0].fit.false_negative_max, kept[0].fit.false_negative_max);
  EXPECT_EQ(resume.finished[0].fit.report(), kept[0].fit.report());
  int rounds_run = 0;
  resume.round_finished = [&](const CalibrationRound&) { ++rounds_run; };
  const CalibrationSummary resumed = calibrate_zone(f, o, resume);
  EXPECT_EQ(rounds_run, 1);  // only the dropped round is run again
  EXPECT_TRUE(resumed.confirmed()) << resumed.report();
  EXPECT_EQ(resumed.margin, whole.margin);
  EXPECT_EQ(resumed.confirm.report(), whole.confirm.report());

  // Another identity (other options), or rounds of another zone, are refused with a reason.
  CalibrationOptions other = o;
  other.step = 0.5;
  EXPECT_THROW(read_calibration_rounds(path, calibration_identity("zone.h5", other)),
               std::runtime_error);
  ZoneFile another = f;
  another.zone[0] = -1;
  try {
    calibrate_zone(another, o, resume);
    FAIL() << "rounds of another zone were kept";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("zone fraction"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(TrialLattice, PointsAreDistinctShiftedAndDenseNearZero) {
  const auto a = plane_lattice(239, 1), b = plane_lattice(239, 1), c = plane_lattice(239, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  std::set<std::array<double, 2>> unique(a.begin(), a.end());
  EXPECT_EQ(unique.size(), 239u);
  for (const auto& p : a)
    for (double u : p) EXPECT_TRUE(u >= 0 && u < 1);
  // Each row of a rank-1 lattice with generator (1, a), a coprime with n, holds one point.
  std::set<int> rows;
  for (const auto& p : a) rows.insert(int(std::floor(p[1] * 239 + 1e-9)) % 239);
  EXPECT_EQ(rows.size(), 239u);
  EXPECT_DOUBLE_EQ(dense_near_zero(0.5, -50, 95), 0);
  EXPECT_DOUBLE_EQ(dense_near_zero(1.0, -50, 95), 95);
  EXPECT_DOUBLE_EQ(dense_near_zero(0.0, -50, 95), -50);
  EXPECT_DOUBLE_EQ(dense_near_zero(0.75, -50, 95), 95 * 0.25);
  EXPECT_DOUBLE_EQ(dense_near_zero(0.5, 2, 4), 3);  // 0 outside: uniform
}

TEST(VerificationOptions, NameTheBadField) {
  VerifyOptions v;
  v.trials = 0;
  EXPECT_THROW(v.validate(), std::invalid_argument);
  FalsifyOptions f;
  f.band = -1;
  try {
    f.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("band"), std::string::npos);
  }
  ContenderMpcOptions m;
  m.prediction_step = 1;
  EXPECT_THROW(m.validate(), std::invalid_argument);
  ZoneFile nobase = raised_zone(Turn{}, 1.0f);
  nobase.baseline.clear();
  VerifyOptions b;
  b.dataset = ZoneDataset::Baseline;
  EXPECT_THROW(verify_zone(Zone(nobase), b), std::invalid_argument);
  EXPECT_THROW(parse_zone_dataset("both"), std::invalid_argument);
}

}  // namespace
}  // namespace hjzones
