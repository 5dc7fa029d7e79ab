// The turn's maneuver-free baseline checked on its own model, the ego off its rail: the free
// joint's dynamics against its Hamiltonian, a contender parked ahead of the rail's start that a
// straight-driving ego hits at the closed-form time and the rail's ego provably never reaches,
// and both instruments on a turn grid whose baseline misses such states (found, re-simulated here
// by a separate world-frame integrator), the zone's instruments still on the rail.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bicycle.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/simulation.hpp"
#include "hjzones/systems/free_ego.hpp"
#include "hjzones/verification.hpp"
#include "zone_fixtures.hpp"

namespace hjzones {
namespace {

using maneuvers::Turn;
using systems::JointInputs;
using systems::VehicleLimits;
using test_fixtures::Bicycle;
constexpr double pi = std::numbers::pi;

TEST(FreeEgoJoint, DynamicsLieInTheRateRangesAndTheMinimisingInputsGiveH) {
  const VehicleLimits ego{.steer_max = 0.45, .speed_max = 10}, contender{.speed_max = 12};
  const systems::FreeEgoJoint joint(ego, contender);
  const systems::FreeEgo alone(ego);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int round = 0; round < 200; ++round) {
    // Speeds on their bounds too, where the acceleration set is one-sided.
    const double ve = round % 7 == 0 ? 0.0 : round % 7 == 1 ? 10.0 : 5 + 5 * u(rng);
    const double vc = round % 5 == 0 ? 12.0 : 6 + 6 * u(rng);
    const Point<double, 6> x =
        trig_point<6>({30 * u(rng), 30 * u(rng), 3 * u(rng), 3 * u(rng), ve, vc});
    std::array<double, 6> p;
    for (double& c : p) c = u(rng);
    if (round % 3 == 0) p[2] = 0;  // a vanishing coefficient: any steering minimises
    const auto range = joint.rate_ranges(x);
    auto admissible = [&](const VehicleLimits& l, double v, double s) {
      const RateRange<double> a = systems::admissible_accel(l, v);
      return systems::VehicleInputs<double>{a.lo + (a.hi - a.lo) * (s + 1) / 2, s * l.steer_max};
    };
    const JointInputs<double> any{admissible(ego, ve, u(rng)), admissible(contender, vc, u(rng))};
    const auto f = joint.dynamics(x, any);
    for (int i = 0; i < 6; ++i) {
      const double slack = 1e-12 * (1 + std::abs(f[std::size_t(i)]));
      EXPECT_GE(f[std::size_t(i)], range[std::size_t(i)].lo - slack) << round << " " << i;
      EXPECT_LE(f[std::size_t(i)], range[std::size_t(i)].hi + slack) << round << " " << i;
    }
    const auto ego_f = alone.dynamics(trig_point<2>({x.x[2], ve}), any.ego);
    EXPECT_EQ(ego_f[0], f[2]);  // the ego alone is the joint's ego part
    EXPECT_EQ(ego_f[1], f[4]);
    const auto best = joint.dynamics(x, joint.optimal_inputs(x, p));
    double pf = 0;
    for (int i = 0; i < 6; ++i) pf += p[std::size_t(i)] * best[std::size_t(i)];
    EXPECT_NEAR(pf, joint.hamiltonian(x, p), 1e-9 * (1 + std::abs(pf))) << round;
  }
  // At the rail's steering the free ego turns as the rail does.
  const systems::RailJoint rail(ego, contender, 20, -1);
  const Point<double, 6> x = trig_point<6>({5, 5, 0.3, 1, 7, 3});
  const JointInputs<double> on_rail{{1, rail.rail_steer}, {-2, 0.2}};
  const auto free_f = joint.dynamics(x, on_rail), rail_f = rail.dynamics(x, on_rail);
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(free_f[std::size_t(i)], rail_f[std::size_t(i)], 1e-12) << i;
}

// The turn's default scenario (a left turn on a 20 m rail, speeds in [0, 10] m/s).
Scenario turn_scenario() {
  return default_scenario(Turn{});
}

// A turn zone file whose zone and baseline values are `v` everywhere (+1: every collision a miss).
ZoneFile raised_turn(float v) {
  ZoneFile f;
  f.scenario = turn_scenario();
  f.header.axes = f.scenario.axes;
  f.zone.assign(std::size_t(point_count(f.scenario.axes)), v);
  f.baseline = f.zone;
  return f;
}

// A contender parked D = 40 m straight ahead of the rail's start: the ego, at 10 m/s, hits it at
// t = (D - r_col) / v_E driving straight on; on the rail, which curves away, it stays
// sqrt(D^2 + R^2) - R = 24.7 m from it or more (the rail's circle, centre R to the left).
TEST(FreeEgoJoint, AStraightEgoHitsAContenderParkedAheadThatTheRailNeverReaches) {
  const Scenario sc = turn_scenario();
  const Turn& turn = std::get<Turn>(sc.maneuver);
  const auto model = turn.model(sc.ego, sc.contender, sc.collision_radius);
  const double D = 40, v = 10, R = turn.rail_radius, h = 0.01;
  const std::array<double, 6> z0{D, 0, 0, pi / 3, v, 0};
  const int steps = int(std::lround(sc.horizon / h));
  auto inputs = [&](double ego_steer) {
    return [=](int, const auto&) { return JointInputs<double>{{0, ego_steer}, {0, 0}}; };
  };
  auto never = [](int, const auto&) { return false; };
  const auto straight = simulate_joint(model.free_joint, z0, steps, h, inputs(0.0), never);
  const TrajectoryValue hit = trajectory_value(model, straight, sc.completion);
  EXPECT_LE(hit.baseline, 0);
  EXPECT_NEAR(hit.contact_time, (D - sc.collision_radius) / v, h + 1e-9);
  const auto rail = simulate_joint(model.joint, z0, steps, h, inputs(0.0), never);
  const TrajectoryValue miss = trajectory_value(model, rail, sc.completion);
  EXPECT_GT(miss.closest_distance, std::hypot(D, R) - R - 1e-9);
  EXPECT_GT(miss.baseline, 0);
  // The free ego at the rail's steering drives the rail.
  const auto along =
      simulate_joint(model.free_joint, z0, steps, h, inputs(model.joint.rail_steer), never);
  ASSERT_EQ(along.states.size(), rail.states.size());
  for (std::size_t k = 0; k < rail.states.size(); k += 40)
    for (int i = 0; i < 6; ++i)
      EXPECT_NEAR(along.states[k][std::size_t(i)], rail.states[k][std::size_t(i)], 1e-9) << k;
}

// The protocol's runs from the parked contender's state, the contender now the MPC (from rest it
// covers at most 1.5 t^2 m in t seconds): on the rail at every profile it cannot reach the ego
// (the closest approach minus that reach stays above r_col, 2.2 m to spare); straight on at the
// kept speed it meets it no later than the parked contender would. The baseline is raised to +1,
// so the collision is a miss the rail's protocol would not see.
TEST(FreeEgoVerify, TheProtocolsStraightRunHitsWhereTheRailsRunsCannot) {
  const ZoneFile f = raised_turn(1.0f);
  VerifyOptions o;
  o.dataset = ZoneDataset::Baseline;
  const std::vector<double> z0{40, 0, 0, pi, 10, 0};
  const std::vector<double> profiles = Turn{}.default_profiles(f.scenario.ego);
  ASSERT_EQ(profiles[1], 0.0);  // the speed kept
  for (int p = 0; p < int(profiles.size()); ++p) {
    const WorldRun run = verify_run(Zone(f), o, z0, p, 0);
    EXPECT_GT(run.value.baseline, 0) << p;
    EXPECT_GT(run.value.closest_distance, f.scenario.collision_radius) << p;
  }
  const WorldRun straight = verify_run(Zone(f), o, z0, 1, 1);
  EXPECT_LE(straight.value.baseline, 0);
  EXPECT_LE(straight.value.contact_time, (40 - f.scenario.collision_radius) / 10 + 0.01 + 1e-9);
  for (const Pose& e : straight.ego) EXPECT_EQ(e.heading, 0.0);  // straight on along x
  // The mirrored turn: the ego heads to the right of its start.
  const WorldRun right = verify_run(Zone(f), o, z0, 1, 2);
  EXPECT_LT(right.ego.back().heading, -0.5);
  EXPECT_LT(right.ego.back().y, -5);
  EXPECT_THROW(verify_run(Zone(f), o, z0, 1, 3), std::invalid_argument);
  o.dataset = ZoneDataset::Zone;  // the zone's ego stays on its rail: no choices
  EXPECT_THROW(verify_run(Zone(f), o, z0, 1, 0), std::invalid_argument);
}

// The protocol on a baseline raised to +1: three steering choices per profile; a trial that sees
// no collision ran every one; a trial's record is its run's, re-simulated. The zone's trials
// name no choice and run one per profile.
TEST(FreeEgoVerify, RunsEveryProfileAtEachSteeringChoice) {
  const ZoneFile f = raised_turn(1.0f);
  VerifyOptions o;
  o.trials = 48, o.headings = 2, o.ego_speeds = 2, o.contender_speeds = 1;
  o.profiles = {0.0, 3.0};
  o.dataset = ZoneDataset::Baseline;
  const VerifyResult r = verify_zone(Zone(f), o);
  const double rail = std::atan(f.scenario.ego.wheelbase / Turn{}.rail_radius);
  ASSERT_EQ(r.steerings.size(), 3u);
  EXPECT_DOUBLE_EQ(r.steerings[0], rail);
  EXPECT_EQ(r.steerings[1], 0.0);
  EXPECT_DOUBLE_EQ(r.steerings[2], -rail);
  int observed = 0;
  for (const Trial& t : r.trials) {
    ASSERT_GE(t.steering, 0);
    ASSERT_LT(t.steering, 3);
    // Unobserved, it ran all six; else runs went profile by profile at one choice, then the
    // next, until the first collision.
    const int runs = t.observed ? 2 * t.steering + t.profile + 1 : 6;
    EXPECT_EQ(t.completing_runs, runs) << t.index;
    observed += t.observed;
    const WorldRun again = verify_run(Zone(f), o, t.state, t.profile, t.steering);
    EXPECT_EQ(again.value.baseline, t.value) << t.index;
  }
  EXPECT_GT(observed, 0);
  EXPECT_LT(observed, int(r.trials.size()));

  o.dataset = ZoneDataset::Zone;
  const VerifyResult z = verify_zone(Zone(f), o);
  EXPECT_TRUE(z.steerings.empty());
  for (const Trial& t : z.trials) {
    EXPECT_EQ(t.steering, -1);
    EXPECT_LE(t.completing_runs, 2);
  }
}

// The free ego's trials file names each run's steering choice and resumes; a trials file whose
// runs name none (the rail's ego) is refused for the free ego's baseline.
TEST(FreeEgoVerify, ItsTrialsFileHoldsTheSteeringAndAFileWithoutIsRefused) {
  const ZoneFile f = raised_turn(1.0f);
  VerifyOptions o;
  o.trials = 16, o.headings = 1, o.ego_speeds = 1, o.contender_speeds = 1;
  o.profiles = {0.0};
  o.dataset = ZoneDataset::Baseline;
  const VerifyResult r = verify_zone(Zone(f), o);
  const std::string csv = ::testing::TempDir() + "/hjzones_free_trials.csv";
  write_trials_csv(csv, r);
  const std::vector<Trial> back = read_trials_csv(csv, r.axis_names);
  ASSERT_EQ(back.size(), r.trials.size());
  for (std::size_t i = 0; i < back.size(); ++i) EXPECT_EQ(back[i].steering, r.trials[i].steering);
  const VerifyResult resumed = verify_zone(Zone(f), o, {}, back);
  for (std::size_t i = 0; i < back.size(); ++i)
    EXPECT_EQ(resumed.trials[i].value, r.trials[i].value);
  VerifyResult railed = r;
  railed.steerings.clear();
  for (Trial& t : railed.trials) t.steering = -1;
  write_trials_csv(csv, railed);
  const std::vector<Trial> no_steering = read_trials_csv(csv, r.axis_names);
  try {
    verify_zone(Zone(f), o, {}, no_steering);
    FAIL() << "a trials file without the steering choices was resumed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("steering"), std::string::npos) << e.what();
  }
  std::remove(csv.c_str());
}

// A turn grid (x_R in [40, 72], y_R in [-16, 8], spacing 4 m) whose datasets are +0.5 at the
// nodes x_R in {56, 60}, y_R in {-4, 0}, psi_E = 0, psi_C within 30 degrees of pi (facing the
// ego), v_E = 10, v_C = 0 and -1 elsewhere, searched at the maneuver's start (psi_E = 0), so that
// every state searched (0 < V, interpolated multilinearly) has x_R > 54.67, -5.34 < y_R < 1.34,
// v_E > 8.88 and v_C < 1.12: the contender nearly parked 55 to 61 m ahead, facing the ego. From
// there the rail's ego cannot be reached: the contender covers at most v_C t + 1.5 t^2 m in t
// seconds, and brute force over the rail's reachable arcs (from any v_E, braking at 6 m/s^2 to
// accelerating at 3) and the region's corners leaves 6.7 m to spare beyond r_col. The free ego,
// heading for the contender, covers 36 m or more.
ZoneFile far_ahead_zone() {
  Scenario sc = turn_scenario();
  sc.axes[0].lower = 40, sc.axes[0].upper = 72, sc.axes[0].points = 9;
  sc.axes[1].lower = -16, sc.axes[1].upper = 8, sc.axes[1].points = 7;
  auto value = [](const std::vector<double>& x) {
    auto on = [](double v, double node) { return std::abs(v - node) < 1e-9; };
    const bool node = (on(x[0], 56) || on(x[0], 60)) && (on(x[1], -4) || on(x[1], 0)) &&
                      on(x[2], 0) && std::abs(std::remainder(x[3] - pi, 2 * pi)) < 0.6 &&
                      on(x[4], 10) && on(x[5], 0);
    return node ? 0.5 : -1.0;
  };
  return test_fixtures::zone_of(sc, value, value);
}

FalsifyOptions far_ahead_search(ZoneDataset dataset) {
  FalsifyOptions o;
  o.states = 16;
  o.band = 1.0;
  o.random_share = 0;
  o.at_start = true;
  o.search.evaluations = 300;
  o.dataset = dataset;
  o.threads = 2;
  return o;
}

TEST(FreeEgoFalsify, FindsCollisionsOffTheRailThatReallyHappenAndTheZoneKeepsItsRail) {
  const ZoneFile f = far_ahead_zone();
  const Scenario& sc = f.scenario;
  const double rail = std::atan(sc.ego.wheelbase / Turn{}.rail_radius);
  const FalsifyResult r = falsify_zone(Zone(f), far_ahead_search(ZoneDataset::Baseline));
  ASSERT_EQ(r.searched.size(), 16u);
  for (const SearchedState& s : r.searched) {  // the region drawn
    ASSERT_GT(s.state[0], 54.66);
    ASSERT_LT(s.state[1], 1.34);
    ASSERT_EQ(s.state[2], 0.0);
    ASSERT_GT(s.state[4], 8.88);
    ASSERT_LT(s.state[5], 1.12);
  }
  EXPECT_GE(r.counterexamples.size(), 8u);  // 16 when written; most face each other closely
  for (const Counterexample& c : r.counterexamples) {
    EXPECT_LE(c.value.baseline, 0);
    // The ego leaves its rail: no rail trajectory collides from here.
    bool off_rail = false;
    for (const auto& in : c.inputs) off_rail = off_rail || std::abs(in[1] - rail) > 1e-6;
    EXPECT_TRUE(off_rail) << "state " << c.index;
    // Re-simulated in the world: x_R, y_R, psi_E, psi_C, v_E, v_C, the ego from the origin.
    Bicycle e{0, 0, c.state[2], c.state[4]}, k{c.state[0], c.state[1], c.state[3], c.state[5]};
    const double h = 0.001;
    double closest = std::hypot(k.x - e.x, k.y - e.y);
    for (int n = 0; n * h < sc.horizon; ++n) {
      const auto& in = c.inputs[std::size_t(
          std::min<int>(int(c.inputs.size()) - 1, int(n * h / c.piece_seconds)))];
      e = test_fixtures::step(e, in[0], in[1], sc.ego, h);
      k = test_fixtures::step(k, in[2], in[3], sc.contender, h);
      closest = std::min(closest, std::hypot(k.x - e.x, k.y - e.y));
    }
    EXPECT_LE(closest, sc.collision_radius + 0.02) << "state " << c.index;
  }
  // The zone's search, on the same states, keeps the ego on its rail and finds nothing.
  const FalsifyResult z = falsify_zone(Zone(f), far_ahead_search(ZoneDataset::Zone));
  ASSERT_EQ(z.searched.size(), 16u);
  EXPECT_EQ(z.counterexamples.size(), 0u);
  for (const SearchedState& s : z.searched) EXPECT_GT(s.best_value, 0) << s.index;
}

// On the baseline the free ego's heading axis is no face of the modelling box (its solve's psi_E is
// periodic, the file's range a window onto it): a state next to a psi_E face is not at a box
// face, and a counterexample whose ego turns past the range (re-simulated here) stays inside.
// On the zone, where the rail's model is cut off there, the psi_E faces are box faces.
TEST(FreeEgoFalsify, TheFreeEgosHeadingIsNoFaceOfTheBox) {
  const ZoneFile f = raised_turn(0.5f);
  FalsifyOptions o;
  o.states = 24, o.band = 1.0, o.random_share = 0, o.search.evaluations = 200, o.threads = 2;
  o.dataset = ZoneDataset::Baseline;
  const FalsifyResult base = falsify_zone(Zone(f), o);
  o.dataset = ZoneDataset::Zone;
  const FalsifyResult zone = falsify_zone(Zone(f), o);
  ASSERT_EQ(base.searched.size(), zone.searched.size());
  auto near = [&](const SearchedState& s, int a) {
    const Axis& x = f.header.axes[std::size_t(a)];
    const double v = s.state[std::size_t(a)], cell = x.spacing() * (1 - 1e-9);
    return v - x.lower < cell || x.coordinate(x.points - 1) - v < cell;
  };
  int heading_only = 0;
  for (std::size_t i = 0; i < base.searched.size(); ++i) {
    const SearchedState& s = base.searched[i];
    ASSERT_EQ(s.state, zone.searched[i].state);  // the same draws: the datasets are equal
    EXPECT_EQ(s.at_box_face, near(s, 0) || near(s, 1)) << i;
    EXPECT_EQ(zone.searched[i].at_box_face, near(s, 0) || near(s, 1) || near(s, 2)) << i;
    heading_only += near(s, 2) && !near(s, 0) && !near(s, 1);
  }
  EXPECT_GT(heading_only, 0);  // the case that differs was drawn
  int turned_past = 0;
  const Axis& psi = f.header.axes[2];
  for (const Counterexample& c : base.counterexamples) {
    EXPECT_NE(c.leaving_axis, 2) << "state " << c.index;
    Bicycle e{0, 0, c.state[2], c.state[4]};
    bool past = false;
    for (int n = 0; n * 0.001 < c.value.contact_time; ++n) {
      const auto& in = c.inputs[std::size_t(
          std::min<int>(int(c.inputs.size()) - 1, int(n * 0.001 / c.piece_seconds)))];
      e = test_fixtures::step(e, in[0], in[1], f.scenario.ego, 0.001);
      past = past || e.psi < psi.lower - 0.01 || e.psi > psi.upper + 0.01;
    }
    turned_past += past;
  }
  EXPECT_GT(turned_past, 0);  // a free ego's path through the window's edge was found
}

}  // namespace
}  // namespace hjzones
