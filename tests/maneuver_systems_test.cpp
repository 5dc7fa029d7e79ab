// The maneuver models (lane change, turn) against independent truths: the dynamics written out
// again here from zones.md section 1, minimised by brute force over a grid of admissible inputs
// (the speed-saturated acceleration interval, steering in [-steer_max, steer_max]), and
// hand-checked level-function values.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/maneuvers.hpp"
#include "hjzones/system.hpp"
#include "hjzones/systems/lane_frame.hpp"
#include "hjzones/systems/rail.hpp"
#include "hjzones/systems/vehicle.hpp"

namespace hjzones {
namespace {

using systems::VehicleLimits;
constexpr double pi = std::numbers::pi;

static_assert(System<systems::LaneFrameEgo, double> && System<systems::LaneFrameEgo, float>);
static_assert(System<systems::LaneFrameJoint, double> && System<systems::LaneFrameJoint, float>);
static_assert(System<systems::RailEgo, double> && System<systems::RailEgo, float>);
static_assert(System<systems::RailJoint, double> && System<systems::RailJoint, float>);
static_assert(SeparableSystem<systems::LaneFrameEgo, float> &&
              SeparableSystem<systems::LaneFrameJoint, float> &&
              SeparableSystem<systems::RailEgo, float> &&
              SeparableSystem<systems::RailJoint, float>);

using Vec = std::array<double, 8>;  // a state, costate or input vector; the first n entries used
struct Range {
  double lo, hi;
};
using Ranges = std::array<Range, 8>;  // input ranges, or rate ranges per state axis

template <int N>
Point<double, N> point(const Vec& x) {
  Point<double, N> p;
  for (int k = 0; k < N; ++k) p.x[k] = x[k], p.sin[k] = std::sin(x[k]), p.cos[k] = std::cos(x[k]);
  return p;
}
template <int N>
std::array<double, N> head(const Vec& v) {
  std::array<double, N> r;
  std::copy_n(v.begin(), N, r.begin());
  return r;
}
template <std::size_t N>
Vec widen(const std::array<double, N>& a) {
  Vec r{};
  std::copy(a.begin(), a.end(), r.begin());
  return r;
}
template <std::size_t N>
Ranges ranges_of(const std::array<RateRange<double>, N>& a) {
  Ranges r{};
  for (std::size_t i = 0; i < N; ++i) r[i] = {a[i].lo, a[i].hi};
  return r;
}

// The admissible acceleration interval restated from zones.md section 1 and the brief:
// speeds within 1e-6 of the speed range from a bound count as on it.
Range accel_range(const VehicleLimits& l, double v) {
  const double tol = 1e-6 * (l.speed_max - l.speed_min);
  if (v <= l.speed_min + tol) return {0.0, l.accel_max};
  if (v >= l.speed_max - tol) return {l.accel_min, 0.0};
  return {l.accel_min, l.accel_max};
}
Range steer_range(const VehicleLimits& l) {
  return {-l.steer_max, l.steer_max};
}

// A speed by mode: on each bound, a rounding error inside each bound, or inside.
double speed(const VehicleLimits& l, int mode, std::mt19937& rng) {
  const double tol = 1e-6 * (l.speed_max - l.speed_min);
  switch (mode % 6) {
    case 0:
      return l.speed_min;
    case 1:
      return l.speed_max;
    case 2:
      return l.speed_min + 0.5 * tol;
    case 3:
      return l.speed_max - 0.5 * tol;
    default:
      return std::uniform_real_distribution<double>(l.speed_min, l.speed_max)(rng);
  }
}

struct SpeedAxis {
  int state_axis;   // the speed coordinate
  int accel_input;  // its acceleration's index in the input vector
  VehicleLimits limits;
};

// One model: the system under test wrapped to Vec, and the independent truth.
struct Case {
  std::string name;
  int n = 0;                                         // state dimension
  int m = 0;                                         // number of inputs
  std::function<Vec(const Vec& x, const Vec& u)> f;  // truth: f(x, u) from zones.md
  std::function<Ranges(const Vec& x)> ranges;        // truth: admissible inputs
  std::function<double(const Vec& x, const Vec& p)> hamiltonian;
  std::function<Vec(const Vec& x)> bounds;
  std::function<Ranges(const Vec& x)> rates;  // the system's rate_ranges, one per state axis
  std::function<Vec(const Vec& x, const Vec& p)> optimal;  // in the layout of f's inputs
  std::function<Vec(std::mt19937& rng, int k)> state;      // k selects the speed modes
  std::vector<SpeedAxis> speeds;
  std::vector<bool> drift;  // the system's drift_axes, if it declares them
};
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// Limits that differ from the defaults in every field, to catch ego/contender mix-ups.
const VehicleLimits other_limits{3.1, -8, 2, 0.4, 1, 12};

Case ego_lane_change_case() {
  const VehicleLimits l{};
  const systems::LaneFrameEgo sys(l);
  Case c;
  c.name = "LaneFrameEgo";
  c.n = 3, c.m = 2;  // u = (a, delta)
  c.f = [l](const Vec& x, const Vec& u) {
    return Vec{x[2] * std::sin(x[1]), x[2] * std::tan(u[1]) / l.wheelbase, u[0]};
  };
  c.ranges = [l](const Vec& x) { return Ranges{accel_range(l, x[2]), steer_range(l)}; };
  c.hamiltonian = [sys](const Vec& x, const Vec& p) {
    return sys.hamiltonian(point<3>(x), head<3>(p));
  };
  c.bounds = [sys](const Vec& x) { return widen(sys.partial_bounds(point<3>(x))); };
  c.rates = [sys](const Vec& x) { return ranges_of(sys.rate_ranges(point<3>(x))); };
  c.optimal = [sys](const Vec& x, const Vec& p) {
    const auto u = sys.optimal_inputs(point<3>(x), head<3>(p));
    return Vec{u.accel, u.steer};
  };
  c.state = [l](std::mt19937& rng, int k) {
    return Vec{uniform(rng, -2, 6), uniform(rng, -pi, pi), speed(l, k, rng)};
  };
  c.speeds = {{2, 0, l}};
  return c;
}

Case joint_lane_change_case() {
  const VehicleLimits le{}, lc = other_limits;
  const systems::LaneFrameJoint sys(le, lc);
  Case c;
  c.name = "LaneFrameJoint";
  c.drift.assign(sys.drift_axes.begin(), sys.drift_axes.end());
  c.n = 7, c.m = 4;  // u = (a_E, delta_E, a_C, delta_C)
  c.f = [le, lc](const Vec& x, const Vec& u) {
    const double ve = x[5], vc = x[6];
    return Vec{vc * std::cos(x[4]) - ve * std::cos(x[3]),
               ve * std::sin(x[3]),
               vc * std::sin(x[4]),
               ve * std::tan(u[1]) / le.wheelbase,
               vc * std::tan(u[3]) / lc.wheelbase,
               u[0],
               u[2]};
  };
  c.ranges = [le, lc](const Vec& x) {
    return Ranges{accel_range(le, x[5]), steer_range(le), accel_range(lc, x[6]), steer_range(lc)};
  };
  c.hamiltonian = [sys](const Vec& x, const Vec& p) {
    return sys.hamiltonian(point<7>(x), head<7>(p));
  };
  c.bounds = [sys](const Vec& x) { return widen(sys.partial_bounds(point<7>(x))); };
  c.rates = [sys](const Vec& x) { return ranges_of(sys.rate_ranges(point<7>(x))); };
  c.optimal = [sys](const Vec& x, const Vec& p) {
    const auto u = sys.optimal_inputs(point<7>(x), head<7>(p));
    return Vec{u.ego.accel, u.ego.steer, u.contender.accel, u.contender.steer};
  };
  c.state = [le, lc](std::mt19937& rng, int k) {
    return Vec{uniform(rng, -30, 30), uniform(rng, -2, 6),   uniform(rng, -2, 6),
               uniform(rng, -pi, pi), uniform(rng, -pi, pi), speed(le, k % 6, rng),
               speed(lc, k / 6, rng)};
  };
  c.speeds = {{5, 0, le}, {6, 2, lc}};
  return c;
}

Case ego_rail_case() {
  const VehicleLimits l = maneuvers::Turn::default_limits();
  const systems::RailEgo sys(l, 20.0, 1);
  Case c;
  c.name = "RailEgo";
  c.n = 2, c.m = 1;  // u = (a)
  c.f = [](const Vec& x, const Vec& u) { return Vec{x[1] / 20.0, u[0]}; };
  c.ranges = [l](const Vec& x) { return Ranges{accel_range(l, x[1])}; };
  c.hamiltonian = [sys](const Vec& x, const Vec& p) {
    return sys.hamiltonian(point<2>(x), head<2>(p));
  };
  c.bounds = [sys](const Vec& x) { return widen(sys.partial_bounds(point<2>(x))); };
  c.rates = [sys](const Vec& x) { return ranges_of(sys.rate_ranges(point<2>(x))); };
  c.optimal = [sys](const Vec& x, const Vec& p) {
    return Vec{sys.optimal_inputs(point<2>(x), head<2>(p)).accel};
  };
  c.state = [l](std::mt19937& rng, int k) {
    return Vec{uniform(rng, -0.5, 2.0), speed(l, k, rng)};
  };
  c.speeds = {{1, 0, l}};
  return c;
}

Case joint_turn_case(bool right) {
  // The right turn uses other limits for both vehicles, a tighter radius and turn_sign -1.
  const VehicleLimits le =
      right ? VehicleLimits{2.5, -5, 2.5, 0.6, 0, 8} : maneuvers::Turn::default_limits();
  const VehicleLimits lc = right ? other_limits : maneuvers::Turn::default_limits();
  const double radius = right ? 15.0 : 20.0, kappa = right ? -1 / 15.0 : 1 / 20.0;
  const systems::RailJoint sys(le, lc, radius, right ? -1 : 1);
  Case c;
  c.name = right ? "RailJointRight" : "RailJoint";
  c.drift.assign(sys.drift_axes.begin(), sys.drift_axes.end());
  c.n = 6, c.m = 3;  // u = (a_E, a_C, delta_C)
  c.f = [lc, kappa](const Vec& x, const Vec& u) {
    const double ve = x[4], vc = x[5];
    return Vec{vc * std::cos(x[3]) - ve * std::cos(x[2]),
               vc * std::sin(x[3]) - ve * std::sin(x[2]),
               ve * kappa,
               vc * std::tan(u[2]) / lc.wheelbase,
               u[0],
               u[1]};
  };
  c.ranges = [le, lc](const Vec& x) {
    return Ranges{accel_range(le, x[4]), accel_range(lc, x[5]), steer_range(lc)};
  };
  c.hamiltonian = [sys](const Vec& x, const Vec& p) {
    return sys.hamiltonian(point<6>(x), head<6>(p));
  };
  c.bounds = [sys](const Vec& x) { return widen(sys.partial_bounds(point<6>(x))); };
  c.rates = [sys](const Vec& x) { return ranges_of(sys.rate_ranges(point<6>(x))); };
  c.optimal = [sys](const Vec& x, const Vec& p) {
    const auto u = sys.optimal_inputs(point<6>(x), head<6>(p));
    return Vec{u.ego.accel, u.contender.accel, u.contender.steer};
  };
  c.state = [le, lc](std::mt19937& rng, int k) {
    return Vec{uniform(rng, -40, 40), uniform(rng, -40, 40), uniform(rng, -2, 2),
               uniform(rng, -pi, pi), speed(le, k % 6, rng), speed(lc, k / 6, rng)};
  };
  c.speeds = {{4, 0, le}, {5, 1, lc}};
  return c;
}

std::vector<Case> all_cases() {
  return {ego_lane_change_case(), joint_lane_change_case(), ego_rail_case(), joint_turn_case(false),
          joint_turn_case(true)};
}

// Calls visit(u) for every input on a product grid over the admissible ranges, endpoints
// included (H is linear in a and monotone in tan(delta), so the grid holds exact optima).
template <class F>
void for_each_input(const Case& c, const Vec& x, F&& visit) {
  const int per_axis[5] = {1, 2001, 201, 31, 15};
  const int k = per_axis[c.m];
  const Ranges r = c.ranges(x);
  long total = 1;
  for (int j = 0; j < c.m; ++j) total *= k;
  for (long idx = 0; idx < total; ++idx) {
    Vec u{};
    long rest = idx;
    for (int j = 0; j < c.m; ++j, rest /= k) {
      const long i = rest % k;
      u[j] = i == k - 1 ? r[j].hi : r[j].lo + (r[j].hi - r[j].lo) * double(i) / (k - 1);
    }
    visit(u);
  }
}

double dot(const Vec& a, const Vec& b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

// A random costate, with some components exactly zero (ties in the minimisation).
Vec costate(std::mt19937& rng, int n) {
  Vec p{};
  for (int i = 0; i < n; ++i) p[i] = uniform(rng, 0, 1) < 0.1 ? 0.0 : uniform(rng, -2, 2);
  return p;
}

constexpr int kStates = 120;

class ManeuverSystem : public ::testing::TestWithParam<Case> {};

TEST_P(ManeuverSystem, HamiltonianIsTheBruteForceMinimumAndOptimalInputsAttainIt) {
  const Case& c = GetParam();
  std::mt19937 rng(11);
  int on_bound = 0;
  for (int k = 0; k < kStates; ++k) {
    const Vec x = c.state(rng, k);
    const Vec p = costate(rng, c.n);
    for (const SpeedAxis& s : c.speeds)
      on_bound += x[s.state_axis] == s.limits.speed_min || x[s.state_axis] == s.limits.speed_max;
    double bf = 1e300;
    for_each_input(c, x, [&](const Vec& u) { bf = std::min(bf, dot(p, c.f(x, u), c.n)); });
    const double tol = 1e-9 * std::max(1.0, std::abs(bf));
    EXPECT_NEAR(c.hamiltonian(x, p), bf, tol) << "state " << k;

    const Vec u = c.optimal(x, p);
    const Ranges r = c.ranges(x);
    for (int j = 0; j < c.m; ++j) {
      EXPECT_GE(u[j], r[j].lo) << "state " << k << " input " << j;
      EXPECT_LE(u[j], r[j].hi) << "state " << k << " input " << j;
    }
    EXPECT_NEAR(dot(p, c.f(x, u), c.n), bf, tol) << "state " << k;
  }
  EXPECT_GE(on_bound, kStates / 3);  // the sample does include states on the speed bounds
}

TEST_P(ManeuverSystem, PartialBoundsAreTightAndDominateDerivativesOfH) {
  const Case& c = GetParam();
  std::mt19937 rng(12);
  for (int k = 0; k < kStates; ++k) {
    const Vec x = c.state(rng, k);
    const Vec p = costate(rng, c.n);
    const Vec b = c.bounds(x);
    Vec fmax{};
    for_each_input(c, x, [&](const Vec& u) {
      const Vec f = c.f(x, u);
      for (int i = 0; i < c.n; ++i) fmax[i] = std::max(fmax[i], std::abs(f[i]));
    });
    const double h0 = c.hamiltonian(x, p);
    for (int i = 0; i < c.n; ++i) {
      EXPECT_GE(b[i], fmax[i] - 1e-12) << "state " << k << " axis " << i;
      EXPECT_NEAR(b[i], fmax[i], 1e-6) << "state " << k << " axis " << i;
      const double h = 1e-5;
      for (double sgn : {1.0, -1.0}) {
        Vec q = p;
        q[i] += sgn * h;
        EXPECT_LE(std::abs(c.hamiltonian(x, q) - h0) / h, b[i] + 1e-6)
            << "state " << k << " axis " << i;
      }
    }
  }
}

// The Godunov flux rests on H(x, p) = sum_i min(lo_i p_i, hi_i p_i) with [lo_i, hi_i] the range
// of f_i over the inputs: both checked against the brute-force input grid.
TEST_P(ManeuverSystem, RateRangesAreTheInputRangesOfEachAxisAndSumToH) {
  const Case& c = GetParam();
  std::mt19937 rng(13);
  for (int k = 0; k < kStates; ++k) {
    const Vec x = c.state(rng, k);
    const Vec p = costate(rng, c.n);
    const Ranges r = c.rates(x);
    Vec lo, hi;
    lo.fill(1e300), hi.fill(-1e300);
    for_each_input(c, x, [&](const Vec& u) {
      const Vec f = c.f(x, u);
      for (int i = 0; i < c.n; ++i) lo[i] = std::min(lo[i], f[i]), hi[i] = std::max(hi[i], f[i]);
    });
    double sum = 0;
    for (int i = 0; i < c.n; ++i) {
      EXPECT_NEAR(r[i].lo, lo[i], 1e-9) << "state " << k << " axis " << i;
      EXPECT_NEAR(r[i].hi, hi[i], 1e-9) << "state " << k << " axis " << i;
      // A declared drift axis takes no input: every input gives the same rate, and the kernel's
      // upwinding there is the Godunov flux (godunov.hpp, axis_flux).
      if (!c.drift.empty() && c.drift[std::size_t(i)]) {
        EXPECT_EQ(lo[i], hi[i]) << "state " << k << " axis " << i;
        EXPECT_EQ(r[i].lo, r[i].hi) << "state " << k << " axis " << i;
      }
      sum += std::min(r[i].lo * p[i], r[i].hi * p[i]);
    }
    EXPECT_NEAR(c.hamiltonian(x, p), sum, 1e-9 * (1 + std::abs(sum))) << "state " << k;
  }
}

TEST_P(ManeuverSystem, SpeedBoundsSaturateTheAcceleration) {
  const Case& c = GetParam();
  std::mt19937 rng(13);
  for (const SpeedAxis& s : c.speeds) {
    const VehicleLimits& l = s.limits;
    const double tol = 1e-6 * (l.speed_max - l.speed_min);
    for (int k = 0; k < 10; ++k) {
      Vec x = c.state(rng, 4);  // interior speeds
      Vec p{};
      p[s.state_axis] = uniform(rng, 0.5, 2.0);  // p_v > 0: wants to brake
      const double pv = p[s.state_axis];
      // H = min over the admissible interval of p_v a (every other costate is zero).
      x[s.state_axis] = l.speed_min;
      EXPECT_EQ(c.optimal(x, p)[s.accel_input], 0.0);
      EXPECT_NEAR(c.hamiltonian(x, p), 0.0, 1e-12);
      EXPECT_NEAR(c.bounds(x)[s.state_axis], l.accel_max, 1e-12);
      x[s.state_axis] = l.speed_min + 0.9 * tol;  // within the tolerance: still on the bound
      EXPECT_EQ(c.optimal(x, p)[s.accel_input], 0.0);
      x[s.state_axis] = l.speed_min + 1e-3;  // inside: full braking
      EXPECT_EQ(c.optimal(x, p)[s.accel_input], l.accel_min);
      EXPECT_NEAR(c.hamiltonian(x, p), pv * l.accel_min, 1e-12);
      x[s.state_axis] = l.speed_max;  // braking is allowed at the top speed
      EXPECT_EQ(c.optimal(x, p)[s.accel_input], l.accel_min);

      p[s.state_axis] = -pv;  // p_v < 0: wants to accelerate
      x[s.state_axis] = l.speed_max;
      EXPECT_EQ(c.optimal(x, p)[s.accel_input], 0.0);
      EXPECT_NEAR(c.hamiltonian(x, p), 0.0, 1e-12);
      EXPECT_NEAR(c.bounds(x)[s.state_axis], -l.accel_min, 1e-12);
      x[s.state_axis] = l.speed_max - 0.9 * tol;
      EXPECT_EQ(c.optimal(x, p)[s.accel_input], 0.0);
      x[s.state_axis] = l.speed_max - 1e-3;
      EXPECT_EQ(c.optimal(x, p)[s.accel_input], l.accel_max);
      EXPECT_NEAR(c.hamiltonian(x, p), -pv * l.accel_max, 1e-12);
      EXPECT_NEAR(c.bounds(x)[s.state_axis], std::max(-l.accel_min, l.accel_max), 1e-12);
      x[s.state_axis] = l.speed_min;  // accelerating is allowed at the lowest speed
      EXPECT_EQ(c.optimal(x, p)[s.accel_input], l.accel_max);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Maneuver, ManeuverSystem, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return param_info.param.name;
                         });

// The ego coordinates of a joint model move exactly as the ego model says, and the Hamiltonian
// restricted to the ego costates is the ego model's.
TEST(ManeuverSystems, LaneFrameJointEgoComponentsAreTheEgoModel) {
  const VehicleLimits le{}, lc = other_limits;
  const systems::LaneFrameEgo ego(le);
  const systems::LaneFrameJoint joint(le, lc);
  const auto axes = systems::LaneFrameJoint::ego_axes;
  ASSERT_EQ(axes, (std::array<int, 3>{1, 3, 5}));  // y_E, psi_E, v_E
  const Case truth = joint_lane_change_case();
  std::mt19937 rng(14);
  for (int k = 0; k < 100; ++k) {
    const Vec z = truth.state(rng, k);
    const Ranges r = truth.ranges(z);
    const systems::JointInputs<double> u{{uniform(rng, r[0].lo, r[0].hi), uniform(rng, -0.5, 0.5)},
                                         {uniform(rng, r[2].lo, r[2].hi), uniform(rng, -0.4, 0.4)}};
    const Vec ze{z[1], z[3], z[5]};
    const auto fj = joint.dynamics(point<7>(z), u);
    const auto fe = ego.dynamics(point<3>(ze), u.ego);
    const Vec ft = truth.f(z, {u.ego.accel, u.ego.steer, u.contender.accel, u.contender.steer});
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(fj[i], ft[i], 1e-12) << "axis " << i;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(fj[axes[i]], fe[i], 1e-12) << "ego axis " << i;

    Vec p{}, pe{};
    for (int i = 0; i < 3; ++i) pe[i] = p[axes[i]] = uniform(rng, -2, 2);
    EXPECT_NEAR(joint.hamiltonian(point<7>(z), head<7>(p)),
                ego.hamiltonian(point<3>(ze), head<3>(pe)), 1e-12);
    const auto bj = joint.partial_bounds(point<7>(z));
    const auto be = ego.partial_bounds(point<3>(ze));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(bj[axes[i]], be[i], 1e-12);
    const auto uj = joint.optimal_inputs(point<7>(z), head<7>(p));
    const auto ue = ego.optimal_inputs(point<3>(ze), head<3>(pe));
    EXPECT_EQ(uj.ego.accel, ue.accel);
    EXPECT_EQ(uj.ego.steer, ue.steer);
  }
}

TEST(ManeuverSystems, RailJointEgoComponentsAreTheRailModel) {
  const VehicleLimits le = maneuvers::Turn::default_limits(), lc = other_limits;
  for (int sign : {1, -1}) {
    const systems::RailEgo ego(le, 20.0, sign);
    const systems::RailJoint joint(le, lc, 20.0, sign);
    const auto axes = systems::RailJoint::ego_axes;
    ASSERT_EQ(axes, (std::array<int, 2>{2, 4}));  // psi_E, v_E
    EXPECT_DOUBLE_EQ(ego.curvature, sign / 20.0);
    EXPECT_DOUBLE_EQ(ego.rail_steer, sign * std::atan(2.8 / 20.0));
    std::mt19937 rng(15);
    for (int k = 0; k < 100; ++k) {
      const Vec z{uniform(rng, -40, 40), uniform(rng, -40, 40), uniform(rng, -2, 2),
                  uniform(rng, -pi, pi), speed(le, k % 6, rng), speed(lc, k / 6, rng)};
      const systems::JointInputs<double> u{
          {uniform(rng, -6, 3), ego.rail_steer},
          {uniform(rng, lc.accel_min, lc.accel_max), uniform(rng, -0.4, 0.4)}};
      const Vec ze{z[2], z[4]};
      const auto fj = joint.dynamics(point<6>(z), u);
      const auto fe = ego.dynamics(point<2>(ze), u.ego);
      const double ve = z[4], vc = z[5];
      const Vec ft{vc * std::cos(z[3]) - ve * std::cos(z[2]),
                   vc * std::sin(z[3]) - ve * std::sin(z[2]),
                   ve * sign / 20.0,
                   vc * std::tan(u.contender.steer) / lc.wheelbase,
                   u.ego.accel,
                   u.contender.accel};
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(fj[i], ft[i], 1e-12) << "axis " << i;
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(fj[axes[i]], fe[i], 1e-12) << "ego axis " << i;
      // The rail's position in the fixed frame moves with speed v_E along heading psi_E: the
      // ego part of (x_R', y_R') is -v_E (cos psi_E, sin psi_E).
      EXPECT_NEAR(std::hypot(fj[0] - vc * std::cos(z[3]), fj[1] - vc * std::sin(z[3])), ve, 1e-9);

      Vec p{}, pe{};
      for (int i = 0; i < 2; ++i) pe[i] = p[axes[i]] = uniform(rng, -2, 2);
      EXPECT_NEAR(joint.hamiltonian(point<6>(z), head<6>(p)),
                  ego.hamiltonian(point<2>(ze), head<2>(pe)), 1e-12);
      const auto bj = joint.partial_bounds(point<6>(z));
      const auto be = ego.partial_bounds(point<2>(ze));
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(bj[axes[i]], be[i], 1e-12);
      const auto uj = joint.optimal_inputs(point<6>(z), head<6>(p));
      const auto ue = ego.optimal_inputs(point<2>(ze), head<2>(pe));
      EXPECT_EQ(uj.ego.accel, ue.accel);
      EXPECT_EQ(uj.ego.steer, ue.steer);
      EXPECT_LE(std::abs(uj.ego.steer), le.steer_max);
    }
  }
}

// The solver runs in float as well: the float Hamiltonian agrees with the double one.
TEST(ManeuverSystems, FloatHamiltoniansAgreeWithDouble) {
  const systems::LaneFrameJoint lc(VehicleLimits{}, other_limits);
  const systems::RailJoint turn(maneuvers::Turn::default_limits(),
                                maneuvers::Turn::default_limits(), 20.0, 1);
  std::mt19937 rng(16);
  for (int k = 0; k < 50; ++k) {
    Point<double, 7> xd;
    Point<float, 7> xf;
    std::array<double, 7> pd;
    std::array<float, 7> pf;
    for (int i = 0; i < 7; ++i) {
      const double v =
          i >= 5 ? speed(i == 5 ? VehicleLimits{} : other_limits, k + i, rng) : uniform(rng, -3, 3);
      xd.x[i] = v, xd.sin[i] = std::sin(v), xd.cos[i] = std::cos(v);
      xf.x[i] = float(v), xf.sin[i] = float(xd.sin[i]), xf.cos[i] = float(xd.cos[i]);
      pd[i] = uniform(rng, -2, 2), pf[i] = float(pd[i]);
    }
    const double hd = lc.hamiltonian(xd, pd);
    EXPECT_NEAR(lc.hamiltonian(xf, pf), hd, 1e-5 * (1 + std::abs(hd)));
    Point<double, 6> td;
    Point<float, 6> tf;
    std::array<double, 6> qd;
    std::array<float, 6> qf;
    for (int i = 0; i < 6; ++i) {
      td.x[i] = xd.x[i + 1], td.sin[i] = xd.sin[i + 1], td.cos[i] = xd.cos[i + 1];
      tf.x[i] = xf.x[i + 1], tf.sin[i] = xf.sin[i + 1], tf.cos[i] = xf.cos[i + 1];
      qd[i] = pd[i + 1], qf[i] = pf[i + 1];
    }
    td.x[4] = std::min(td.x[4], 10.0), tf.x[4] = float(td.x[4]);
    const double ht = turn.hamiltonian(td, qd);
    EXPECT_NEAR(turn.hamiltonian(tf, qf), ht, 1e-5 * (1 + std::abs(ht)));
  }
}

TEST(ManeuverSystems, LevelFunctionsOnHandCheckedPoints) {
  using namespace systems;
  // lane change collision: centre distance sqrt(x_R^2 + (y_C - y_E)^2) minus r_col
  EXPECT_NEAR(lane_frame_collision(3.0, 1.0, 5.0, 2.5), 5.0 - 2.5, 1e-15);  // 3-4-5 triangle
  EXPECT_NEAR(lane_frame_collision(0.0, 2.0, 2.0, 2.5), -2.5, 1e-15);       // same place
  EXPECT_NEAR(lane_frame_collision(-2.5, 7.0, 7.0, 2.5), 0.0, 1e-15);       // touching
  EXPECT_NEAR(lane_frame_collision(6.0, -1.0, 7.0, 4.0), 10.0 - 4.0, 1e-15);
  // lane change completion: |y_E - 3.6| - 0.8
  EXPECT_NEAR(maneuvers::lane_change_completion(3.6, 3.6, 0.8), -0.8,
              1e-15);  // on the target lane's centre
  EXPECT_NEAR(maneuvers::lane_change_completion(0.0, 3.6, 0.8), 2.8,
              1e-15);  // still in the start lane
  EXPECT_NEAR(maneuvers::lane_change_completion(2.8, 3.6, 0.8), 0.0,
              1e-15);  // at the tolerance edge
  EXPECT_NEAR(maneuvers::lane_change_completion(4.6, 3.6, 0.8), 0.2, 1e-15);  // overshoot
  EXPECT_NEAR(maneuvers::lane_change_completion(1.0, 0.0, 0.5), 0.5, 1e-15);
  // turn collision: sqrt(x_R^2 + y_R^2) - r_col
  EXPECT_NEAR(rail_collision(-6.0, 8.0, 2.5), 7.5, 1e-15);
  EXPECT_NEAR(rail_collision(1.0, 1.0, 2.5), std::sqrt(2.0) - 2.5, 1e-15);
  EXPECT_NEAR(rail_collision(0.0, 3.0, 3.0), 0.0, 1e-15);
  // turn completion: sign(psi_des) (psi_des - psi_E)
  EXPECT_NEAR(maneuvers::turn_completion(0.0, pi / 2), pi / 2, 1e-15);  // start of a left turn
  EXPECT_NEAR(maneuvers::turn_completion(pi / 2, pi / 2), 0.0, 1e-15);  // done
  EXPECT_NEAR(maneuvers::turn_completion(2.0, pi / 2), pi / 2 - 2,
              1e-15);                                                    // past it: still complete
  EXPECT_NEAR(maneuvers::turn_completion(0.0, -pi / 2), pi / 2, 1e-15);  // right turn not started
  EXPECT_NEAR(maneuvers::turn_completion(-2.0, -pi / 2), pi / 2 - 2, 1e-15);
  EXPECT_NEAR(maneuvers::turn_completion(-1.0, -pi / 2), pi / 2 - 1, 1e-15);  // halfway
}

// Expects `make` to throw E with a message naming every string in `parts`.
template <class E, class F>
void expect_throw_naming(F&& make, const std::vector<std::string>& parts) {
  try {
    make();
    ADD_FAILURE() << "no exception; expected one naming " << parts.front();
  } catch (const E& e) {
    for (const auto& s : parts)
      EXPECT_NE(std::string(e.what()).find(s), std::string::npos) << e.what() << " lacks " << s;
  }
}

TEST(ManeuverSystems, VehicleLimitsValidateNamesTheField) {
  EXPECT_NO_THROW(VehicleLimits{}.validate("ok"));
  EXPECT_NO_THROW(maneuvers::Turn::default_limits().validate("ok"));
  EXPECT_EQ(maneuvers::Turn::default_limits().speed_max, 10.0);
  struct Bad {
    VehicleLimits l;
    const char* field;
  };
  const double nan = std::nan("");
  const std::vector<Bad> bad = {{{.wheelbase = 0}, "wheelbase"},
                                {{.wheelbase = -1}, "wheelbase"},
                                {{.wheelbase = nan}, "wheelbase"},
                                {{.accel_min = 0.5}, "accel_min"},
                                {{.accel_max = -0.5}, "accel_max"},
                                {{.accel_min = 0, .accel_max = 0}, "accel_min"},
                                {{.steer_max = 0}, "steer_max"},
                                {{.steer_max = pi / 2}, "steer_max"},
                                {{.steer_max = -0.1}, "steer_max"},
                                {{.speed_min = 15}, "speed_min"},
                                {{.speed_min = 3, .speed_max = 2}, "speed_min"}};
  for (const Bad& b : bad) {
    expect_throw_naming<std::invalid_argument>([&] { b.l.validate("scenario X"); },
                                               {"scenario X", b.field});
  }
  // Systems validate in their constructors and say which vehicle is wrong.
  const VehicleLimits bad_steer{.steer_max = 2.0};
  expect_throw_naming<std::invalid_argument>([&] { systems::LaneFrameEgo s(bad_steer); },
                                             {"LaneFrameEgo ego", "steer_max"});
  expect_throw_naming<std::invalid_argument>(
      [&] { systems::LaneFrameJoint s(VehicleLimits{}, bad_steer); },
      {"LaneFrameJoint contender", "steer_max"});
  expect_throw_naming<std::invalid_argument>(
      [&] { systems::RailJoint s(VehicleLimits{.wheelbase = 0}, VehicleLimits{}, 20.0, 1); },
      {"RailJoint ego", "wheelbase"});
  expect_throw_naming<std::invalid_argument>(
      [&] { systems::RailEgo s(maneuvers::Turn::default_limits(), 0.0, 1); },
      {"RailEgo", "radius"});
  expect_throw_naming<std::invalid_argument>(
      [&] { systems::RailEgo s(maneuvers::Turn::default_limits(), 20.0, 0); },
      {"RailEgo", "turn_sign"});
  // atan(2.8 / 5) = 0.51 rad exceeds steer_max 0.5: the rail is not drivable.
  expect_throw_naming<std::invalid_argument>(
      [&] {
        systems::RailJoint s(maneuvers::Turn::default_limits(), maneuvers::Turn::default_limits(),
                             5.0, 1);
      },
      {"RailJoint", "radius"});
  EXPECT_NO_THROW(systems::RailJoint(maneuvers::Turn::default_limits(),
                                     maneuvers::Turn::default_limits(), 5.2, 1));
  // Changing a limit after construction leaves the cached gain stale; validate() says so.
  systems::LaneFrameJoint stale;
  EXPECT_NO_THROW(stale.validate());
  stale.contender.steer_max = 0.3;
  expect_throw_naming<std::logic_error>([&] { stale.validate(); }, {"construct anew"});
  systems::RailEgo rail(maneuvers::Turn::default_limits(), 20.0, 1);
  rail.radius = 30;
  expect_throw_naming<std::logic_error>([&] { rail.validate(); }, {"construct anew"});
}

}  // namespace
}  // namespace hjzones
