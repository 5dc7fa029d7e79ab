// The maneuvers' world frames and reference trajectories against independent truths: round trips
// world -> joint -> world and joint -> world -> joint, hand-computed poses, invariance under a
// rigid motion of the world, kinematic conditions for completing a maneuver, and a
// re-simulation of the trajectories' inputs by forward Euler with the dynamics restated here
// from docs/zones.md.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/maneuvers.hpp"
#include "hjzones/systems/vehicle.hpp"
#include "hjzones/world.hpp"

namespace hjzones {
namespace {

using maneuvers::EmergencyStop;
using maneuvers::LaneChange;
using maneuvers::Turn;
using systems::VehicleLimits;
constexpr double pi = std::numbers::pi;

// a - b as an angle, in [-pi, pi] (std::remainder, not the library's wrap_angle).
double angle_difference(double a, double b) {
  return std::remainder(a - b, 2 * pi);
}

void expect_pose_near(const Pose& got, const Pose& want, double tol) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(angle_difference(got.heading, want.heading), 0.0, tol);
  EXPECT_NEAR(got.speed, want.speed, tol);
}

template <std::size_t N>
void expect_joint_near(const std::array<double, N>& got, const std::array<double, N>& want,
                       double tol) {
  for (std::size_t k = 0; k < N; ++k) EXPECT_NEAR(got[k], want[k], tol) << "axis " << k;
}

// A rigid motion of the world: rotation by `angle` about the origin, then translation.
struct RigidMotion {
  double angle, dx, dy;
  std::array<double, 2> point(double x, double y) const {
    const double c = std::cos(angle), s = std::sin(angle);
    return {c * x - s * y + dx, s * x + c * y + dy};
  }
  Pose operator()(const Pose& p) const {
    const auto q = point(p.x, p.y);
    return {q[0], q[1], p.heading + angle, p.speed};
  }
  Frame operator()(const Frame& f) const {
    const auto q = point(f.x, f.y);
    return {q[0], q[1], f.heading + angle};
  }
};

struct Random {
  std::mt19937 engine{20261215};
  double operator()(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine);
  }
  Pose pose() { return {(*this)(-80, 80), (*this)(-80, 80), (*this)(-4, 4), (*this)(0, 15)}; }
  Frame frame() { return {(*this)(-80, 80), (*this)(-80, 80), (*this)(-4, 4)}; }
};

TEST(Frames, WrapAngleIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_angle(pi), -pi);
  EXPECT_DOUBLE_EQ(wrap_angle(-pi), -pi);
  EXPECT_DOUBLE_EQ(wrap_angle(1.5 * pi), -0.5 * pi);
  EXPECT_DOUBLE_EQ(wrap_angle(7.0), 7.0 - 2 * pi);
  EXPECT_DOUBLE_EQ(wrap_angle(-7.0), -7.0 + 2 * pi);
  Random rnd;
  for (int n = 0; n < 1000; ++n) {
    const double a = rnd(-50, 50), w = wrap_angle(a);
    EXPECT_GE(w, -pi);
    EXPECT_LT(w, pi);
    EXPECT_NEAR(angle_difference(w, a), 0.0, 1e-12);
  }
}

// The lane change and the emergency stop share the lane frame; both are checked.
template <class M>
class LaneFrames : public ::testing::Test {};
using LaneFrameManeuvers = ::testing::Types<LaneChange, EmergencyStop>;
TYPED_TEST_SUITE(LaneFrames, LaneFrameManeuvers);

TYPED_TEST(LaneFrames, CarStraightAheadInTheEgoLane) {
  const TypeParam m;
  const double h = 0.3;
  const Frame lane{3, 4, h};
  const Pose ego{3, 4, h, 12};
  const Pose car{3 + 10 * std::cos(h), 4 + 10 * std::sin(h), h, 9};
  expect_joint_near(m.joint_state(ego, car, lane), {10, 0, 0, 0, 0, 12, 9}, 1e-12);
}

TYPED_TEST(LaneFrames, LaneFrameRotatedByAQuarterTurn) {
  // The lane runs north from the origin: along = world y, left = -world x. The ego is 5 m up
  // the road and 1 m to the left (west), heading 0.1 rad left of north; the car is 20 m up the
  // road and 2 m to the right (east), heading west (pi/2 from the lane's direction).
  const TypeParam m;
  const Frame lane{0, 0, pi / 2};
  const Pose ego{-1, 5, pi / 2 + 0.1, 8};
  const Pose car{2, 20, pi, 4};
  const std::array<double, 7> want{15, 1, -2, 0.1, pi / 2, 8, 4};
  expect_joint_near(m.joint_state(ego, car, lane), want, 1e-12);
  // Back: the ego at the reference's position along the road, 1 m west of its centre line.
  const WorldPoses w = m.world_poses(want, lane);
  expect_pose_near(w.ego, {-1, 0, pi / 2 + 0.1, 8}, 1e-12);
  expect_pose_near(w.contender, {2, 15, pi, 4}, 1e-12);
}

TYPED_TEST(LaneFrames, JointToWorldToJoint) {
  const TypeParam m;
  Random rnd;
  for (int n = 0; n < 500; ++n) {
    const Frame lane = rnd.frame();
    const std::array<double, 7> z{rnd(-60, 60), rnd(-3, 7), rnd(-6, 9), rnd(-pi, pi),
                                  rnd(-pi, pi), rnd(0, 15), rnd(0, 15)};
    const WorldPoses w = m.world_poses(z, lane);
    const std::array<double, 7> back = m.joint_state(w.ego, w.contender, lane);
    expect_joint_near(back, z, 1e-9);
    EXPECT_GE(back[4], -pi);
    EXPECT_LT(back[4], pi);
  }
}

TYPED_TEST(LaneFrames, WorldToJointToWorldUpToTheEgoPositionAlongTheRoad) {
  const TypeParam m;
  Random rnd;
  for (int n = 0; n < 500; ++n) {
    const Frame lane = rnd.frame();
    const Pose ego = rnd.pose(), car = rnd.pose();
    const WorldPoses w = m.world_poses(m.joint_state(ego, car, lane), lane);
    // The state drops the ego's position along the road: both come back shifted by it.
    const double ux = std::cos(lane.heading), uy = std::sin(lane.heading);
    const double along = (ego.x - lane.x) * ux + (ego.y - lane.y) * uy;
    auto shifted = [&](const Pose& p) {
      return Pose{p.x - along * ux, p.y - along * uy, p.heading, p.speed};
    };
    expect_pose_near(w.ego, shifted(ego), 1e-9);
    expect_pose_near(w.contender, shifted(car), 1e-9);
  }
}

TYPED_TEST(LaneFrames, InvariantUnderARigidMotionOfTheWorld) {
  const TypeParam m;
  Random rnd;
  for (int n = 0; n < 500; ++n) {
    const Frame lane = rnd.frame();
    const Pose ego = rnd.pose(), car = rnd.pose();
    const RigidMotion g{rnd(-4, 4), rnd(-100, 100), rnd(-100, 100)};
    const std::array<double, 7> z = m.joint_state(ego, car, lane);
    const std::array<double, 7> moved = m.joint_state(g(ego), g(car), g(lane));
    for (int k : {0, 1, 2, 5, 6}) EXPECT_NEAR(moved[k], z[k], 1e-9) << "axis " << k;
    for (int k : {3, 4}) EXPECT_NEAR(angle_difference(moved[k], z[k]), 0.0, 1e-9);
  }
}

Turn turn_with(double radius, double target_heading) {
  Turn t;
  t.rail_radius = radius;
  t.target_heading = target_heading;
  return t;
}

TEST(TurnFrame, RailStartAndAQuarterOfTheWayRound) {
  const Frame start{0, 0, 0};
  for (const double sign : {1.0, -1.0}) {
    const Turn t = turn_with(20, sign * pi / 2);
    // At the start: the ego on the start pose, a car 10 m ahead of it.
    const WorldPoses at_start = t.world_poses({10, 0, 0, 0, 5, 7}, start);
    expect_pose_near(at_start.ego, {0, 0, 0, 5}, 1e-12);
    expect_pose_near(at_start.contender, {10, 0, 0, 7}, 1e-12);
    // A quarter of the way round the circle: the centre is at (0, 20 sign), the ego at
    // (20, 20 sign) heading sign pi/2; a car 10 m to the north of it, heading west.
    const Pose ego{20, 20 * sign, sign * pi / 2, 6}, car{20, 20 * sign + 10, pi, 3};
    const std::array<double, 6> z = t.joint_state(ego, car, start);
    expect_joint_near(z, {0, 10, sign * pi / 2, -pi, 6, 3}, 1e-12);
    const WorldPoses w = t.world_poses(z, start);
    expect_pose_near(w.ego, ego, 1e-12);
    expect_pose_near(w.contender, car, 1e-12);
  }
}

TEST(TurnFrame, PsiEIsTheHeadingReachedAlongTheRail) {
  // Three eighths of a lap left and right, and a right turn's ego heading ahead of pi: not
  // wrapped into [-pi, pi).
  const Frame start{5, -3, 0.7};
  const Pose car{0, 0, 0, 0};
  const Turn left = turn_with(15, pi / 2), right = turn_with(15, -pi / 2);
  EXPECT_NEAR(left.joint_state({0, 0, 0.7 + 1.25 * pi, 1}, car, start)[2], 1.25 * pi, 1e-12);
  EXPECT_NEAR(right.joint_state({0, 0, 0.7 - 1.25 * pi, 1}, car, start)[2], -1.25 * pi, 1e-12);
  EXPECT_NEAR(left.joint_state({0, 0, 0.7 - 0.3, 1}, car, start)[2], -0.3, 1e-12);
  EXPECT_NEAR(right.joint_state({0, 0, 0.7 + 0.3, 1}, car, start)[2], 0.3, 1e-12);
}

TEST(TurnFrame, RoundTrips) {
  Random rnd;
  for (const double sign : {1.0, -1.0}) {
    const double radius = 18;
    const Turn t = turn_with(radius, sign * pi / 2);
    for (int n = 0; n < 500; ++n) {
      const Frame start = rnd.frame();
      // joint -> world -> joint, psi_E within its branch sign psi_E in [-pi/2, 3 pi/2).
      const std::array<double, 6> z{rnd(-50, 70), rnd(-50, 70), sign * rnd(-1.5, 4.6),
                                    rnd(-pi, pi), rnd(0, 10),   rnd(0, 10)};
      const WorldPoses w = t.world_poses(z, start);
      expect_joint_near(t.joint_state(w.ego, w.contender, start), z, 1e-9);
      // world -> joint -> world for an ego on the rail: the start's position rotated by
      // psi_E about the rail's centre (R to the left of the start for a left turn).
      const double psi = sign * rnd(-1.5, 4.6);
      const double cx = start.x - sign * radius * std::sin(start.heading);
      const double cy = start.y + sign * radius * std::cos(start.heading);
      const double ox = start.x - cx, oy = start.y - cy;
      const Pose ego{cx + std::cos(psi) * ox - std::sin(psi) * oy,
                     cy + std::sin(psi) * ox + std::cos(psi) * oy, start.heading + psi, rnd(0, 10)};
      const Pose car = rnd.pose();
      const WorldPoses back = t.world_poses(t.joint_state(ego, car, start), start);
      expect_pose_near(back.ego, ego, 1e-9);
      expect_pose_near(back.contender, car, 1e-9);
    }
  }
}

TEST(TurnFrame, InvariantUnderARigidMotionOfTheWorld) {
  Random rnd;
  for (const double sign : {1.0, -1.0}) {
    const Turn t = turn_with(25, sign * pi / 2);
    for (int n = 0; n < 500; ++n) {
      const Frame start = rnd.frame();
      // The ego's heading kept off the branch's ends, where rounding could change the lap.
      Pose ego = rnd.pose();
      ego.heading = start.heading + sign * rnd(-1.4, 4.5);
      const Pose car = rnd.pose();
      const RigidMotion g{rnd(-4, 4), rnd(-100, 100), rnd(-100, 100)};
      const std::array<double, 6> z = t.joint_state(ego, car, start);
      const std::array<double, 6> moved = t.joint_state(g(ego), g(car), g(start));
      for (int k : {0, 1, 2, 4, 5}) EXPECT_NEAR(moved[k], z[k], 1e-9) << "axis " << k;
      EXPECT_NEAR(angle_difference(moved[3], z[3]), 0.0, 1e-9);
    }
  }
}

// Every input admissible at the state it starts from, the speed (the ego models' last
// coordinate) within its bounds, the samples evenly spaced over the horizon.
template <int N>
void expect_admissible(const EgoTrajectory<N>& tr, const VehicleLimits& lim, double horizon) {
  ASSERT_EQ(tr.states.size(), tr.inputs.size() + 1);
  EXPECT_NEAR(tr.step * double(tr.inputs.size()), horizon, 1e-12);
  EXPECT_LE(tr.step, reference_step);
  for (std::size_t k = 0; k < tr.inputs.size(); ++k) {
    const double v = tr.states[k][N - 1];
    const auto a = systems::admissible_accel(lim, v);
    EXPECT_GE(tr.inputs[k].accel, a.lo);
    EXPECT_LE(tr.inputs[k].accel, a.hi);
    EXPECT_LE(std::abs(tr.inputs[k].steer), lim.steer_max);
  }
  for (const auto& x : tr.states) {
    EXPECT_GE(x[N - 1], lim.speed_min - 1e-12);
    EXPECT_LE(x[N - 1], lim.speed_max + 1e-12);
  }
}

// The trajectory's inputs re-simulated by forward Euler at 1e-4 s with `rate`, the dynamics
// restated from docs/zones.md; every sample within tol of the re-simulation.
template <int N, class Rate>
void expect_resimulated(const EgoTrajectory<N>& tr, Rate rate, double tol) {
  const int substeps = int(std::lround(tr.step / 1e-4));
  const double h = tr.step / substeps;
  std::array<double, N> x = tr.states.front();
  for (std::size_t k = 0; k < tr.inputs.size(); ++k) {
    for (int s = 0; s < substeps; ++s) {
      const std::array<double, N> f = rate(x, tr.inputs[k]);
      for (int i = 0; i < N; ++i) x[i] += h * f[i];
    }
    for (int i = 0; i < N; ++i) ASSERT_NEAR(x[i], tr.states[k + 1][i], tol) << "sample " << k + 1;
  }
}

auto lane_frame_rate(const VehicleLimits& lim) {
  return [lim](const std::array<double, 3>& x, const systems::VehicleInputs<double>& u) {
    return std::array<double, 3>{x[2] * std::sin(x[1]), x[2] * std::tan(u.steer) / lim.wheelbase,
                                 u.accel};
  };
}

TEST(ReferenceTrajectory, LaneChangeReachesTheTargetLane) {
  // Completion is possible by kinematics from these starts: at v_E >= 7 m/s, braking at most
  // 0.5 m/s^2, the speed stays above 5.5 m/s, so the controller's heading bound 0.4 rad allows
  // a lateral speed of 5.5 sin 0.4 = 2.1 m/s: the 2.3 to 4.3 m to the target band take about
  // 2 s of the 3 s horizon, leaving a second for turning in and out (at 5.5 m/s the yaw rate
  // reaches 5.5 tan(0.5) / 2.8 = 1.1 rad/s). It is impossible at v_E = 0.5 m/s: the ego
  // drives 1.5 m in 3 s, short of the 2.8 m to the band.
  const VehicleLimits lim = LaneChange::default_limits();
  const double horizon = LaneChange::default_horizon;
  Random rnd;
  for (const double side : {1.0, -1.0}) {
    LaneChange m;
    m.target_lane = side * 3.6;
    const auto model = m.model(lim, lim, 2.0);
    for (int n = 0; n < 40; ++n) {
      const std::array<double, 3> start{rnd(-0.5, 0.5), rnd(-0.1, 0.1), rnd(7, 15)};
      const double accel = rnd(-0.5, 1.0);
      const auto tr = m.reference_trajectory(lim, start, horizon, accel);
      expect_admissible(tr, lim, horizon);
      EXPECT_LE(model.completion(trig_point<3>(tr.states.back())), 0.0)
          << "start y_E " << start[0] << " psi_E " << start[1] << " v_E " << start[2];
      expect_resimulated(tr, lane_frame_rate(lim), 1e-3);
    }
    const auto slow = m.reference_trajectory(lim, {0, 0, 0.5}, horizon);
    expect_admissible(slow, lim, horizon);
    EXPECT_GT(model.completion(trig_point<3>(slow.states.back())), 0.0);
  }
}

TEST(ReferenceTrajectory, TurnCompletesIffTheRailIsLongEnough) {
  // Along the rail the ego covers d = v_E T + a T^2 / 2 until its speed saturates at a bound
  // v_b (at t_b = (v_b - v_E) / a), then v_b per second; the turn needs
  // d >= R sign(psi_des) (psi_des - psi_E) (nothing where psi_E is past psi_des already). Starts
  // within 0.05 m of the boundary are skipped (the discretisation).
  const VehicleLimits lim = Turn::default_limits();
  const double horizon = Turn::default_horizon;
  Random rnd;
  int completes = 0, fails = 0;
  for (const double sign : {1.0, -1.0}) {
    const Turn m = turn_with(20, sign * pi / 2);
    const auto model = m.model(lim, lim, 2.0);
    for (int n = 0; n < 200; ++n) {
      const std::array<double, 2> start{sign * rnd(-0.4, 2.0), rnd(0, 10)};
      const double a = rnd(-3, 3), v = start[1];
      const double bound = a > 0 ? lim.speed_max : lim.speed_min;
      const double t_b = a != 0 ? (bound - v) / a : horizon;
      const double d = t_b < horizon ? v * t_b + a * t_b * t_b / 2 + bound * (horizon - t_b)
                                     : v * horizon + a * horizon * horizon / 2;
      const double needed = 20 * std::max(0.0, sign * (m.target_heading - start[0]));
      if (needed > 0 && std::abs(d - needed) < 0.05) continue;
      const auto tr = m.reference_trajectory(lim, start, horizon, a);
      expect_admissible(tr, lim, horizon);
      const bool done = model.completion(trig_point<2>(tr.states.back())) <= 0;
      EXPECT_EQ(done, needed == 0 || d > needed)
          << "start psi_E " << start[0] << " v_E " << v << " a " << a;
      (done ? completes : fails) += 1;
      for (const auto& u : tr.inputs) EXPECT_DOUBLE_EQ(u.steer, model.ego.rail_steer);
      expect_resimulated(
          tr,
          [&](const std::array<double, 2>& x, const systems::VehicleInputs<double>& u) {
            return std::array<double, 2>{sign * x[1] / 20, u.accel};
          },
          1e-3);
    }
  }
  EXPECT_GT(completes, 50);
  EXPECT_GT(fails, 50);
}

TEST(ReferenceTrajectory, EmergencyStopStopsInItsLaneIffBrakingSuffices) {
  // Braking at |a| the ego reaches v_stop after (v_E - v_stop) / |a|; it stops within the
  // horizon iff that is <= T (starts within 0.02 s of the boundary skipped). Full braking
  // (6 m/s^2) stops every start within 3 s.
  const VehicleLimits lim = EmergencyStop::default_limits();
  const double horizon = EmergencyStop::default_horizon;
  const EmergencyStop m;
  const auto model = m.model(lim, lim, 2.0);
  Random rnd;
  int completes = 0, fails = 0;
  for (int n = 0; n < 200; ++n) {
    const std::array<double, 3> start{rnd(-0.4, 0.4), rnd(-0.1, 0.1), rnd(0, 15)};
    const bool full = n % 4 == 0;
    const std::optional<double> decel = full ? std::nullopt : std::optional<double>(rnd(1.5, 6));
    const double brake = full ? -lim.accel_min : *decel;
    const double t_stop = (start[2] - m.stop_speed) / brake;
    if (std::abs(t_stop - horizon) < 0.02) continue;
    const auto tr = m.reference_trajectory(lim, start, horizon, decel);
    expect_admissible(tr, lim, horizon);
    const bool done = model.completion(trig_point<3>(tr.states.back())) <= 0;
    EXPECT_EQ(done, t_stop < horizon) << "v_E " << start[2] << " deceleration " << brake;
    if (full) {
      EXPECT_TRUE(done);
    }
    (done ? completes : fails) += 1;
    for (const auto& x : tr.states) EXPECT_LE(model.constraint(trig_point<3>(x)), 0.0);
    expect_resimulated(tr, lane_frame_rate(lim), 1e-3);
  }
  EXPECT_GT(completes, 50);
  EXPECT_GT(fails, 20);
}

TEST(ReferenceTrajectory, RejectsBadArguments) {
  const VehicleLimits lim;
  const EmergencyStop stop;
  EXPECT_THROW((void)stop.reference_trajectory(lim, {0, 0, 10}, 3.0, 0.0), std::invalid_argument);
  EXPECT_THROW((void)stop.reference_trajectory(lim, {0, 0, 10}, 3.0, -2.0), std::invalid_argument);
  const LaneChange lc;
  EXPECT_THROW((void)lc.reference_trajectory(lim, {0, 0, 10}, 0.0), std::invalid_argument);
  EXPECT_THROW(
      (void)lc.reference_trajectory(lim, {0, 0, 10}, std::numeric_limits<double>::quiet_NaN()),
      std::invalid_argument);
}

}  // namespace
}  // namespace hjzones
