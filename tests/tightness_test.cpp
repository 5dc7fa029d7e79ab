// The tightness measure against independent truths: the binomial bound against its closed forms
// and its defining tail sum, a zone of states already in collision (every one a witness) and one
// of states out of reach within the horizon (none can be).
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/scenario.hpp"
#include "hjzones/tightness.hpp"
#include "hjzones/zones.hpp"
#include "zone_fixtures.hpp"

namespace hjzones {
namespace {

using maneuvers::Turn;

// P(X >= k | n, p) summed term by term with binomial coefficients built by multiplication.
double upper_tail(std::int64_t k, std::int64_t n, double p) {
  double sum = 0, coefficient = 1;  // C(n, j)
  for (std::int64_t j = 0; j <= n; ++j) {
    if (j > 0) coefficient *= double(n - j + 1) / double(j);
    if (j >= k) sum += coefficient * std::pow(p, double(j)) * std::pow(1 - p, double(n - j));
  }
  return sum;
}

TEST(BinomialLowerBound, MatchesItsClosedFormsAndItsDefinition) {
  EXPECT_EQ(binomial_lower_bound(0, 10), 0.0);
  EXPECT_NEAR(binomial_lower_bound(10, 10), std::pow(0.05, 0.1), 1e-12);
  // k = 1: 1 - (1 - p)^n = alpha.
  EXPECT_NEAR(binomial_lower_bound(1, 10), 1 - std::pow(0.95, 0.1), 1e-9);
  for (const auto& [k, n] : std::vector<std::pair<int, int>>{{3, 10}, {20, 40}, {37, 50}}) {
    const double p = binomial_lower_bound(k, n);
    EXPECT_NEAR(upper_tail(k, n, p), 0.05, 1e-9) << k << " of " << n;
    EXPECT_LT(p, double(k) / n);
    EXPECT_LT(binomial_lower_bound(k - 1, n), p);  // fewer successes, a lower bound
  }
  // Many trials: near the normal approximation, p - 1.645 sqrt(p (1 - p) / n).
  const double p = 0.6, normal = p - 1.645 * std::sqrt(p * (1 - p) / 4000);
  EXPECT_NEAR(binomial_lower_bound(2400, 4000), normal, 2e-3);
  EXPECT_THROW(binomial_lower_bound(3, 2), std::invalid_argument);
  EXPECT_THROW(binomial_lower_bound(1, 2, 1.0), std::invalid_argument);
}

// The turn's default scenario on a coarse grid, with a 1 s horizon: both vehicles cover at most
// (v_E,max + v_C,max) 1 s, so a contender farther out than that plus the collision radius
// cannot be reached.
Scenario short_turn() {
  Scenario s = default_scenario(Turn{});
  s.horizon = 1.0;
  return s;
}
double distance(const std::vector<double>& z) {
  return std::hypot(z[0], z[1]);
}  // x_R, y_R

TightnessOptions few_states() {
  TightnessOptions o;
  o.states = 16;
  o.search.evaluations = 200;
  o.dataset = ZoneDataset::Baseline;  // no completion asked: J is the closest approach
  o.threads = 2;
  return o;
}

// The centre distance is convex, so its multilinear interpolant lies above it: a state drawn
// with interpolated d - r <= 0 is in collision at t = 0, and every plan collides.
TEST(Tightness, EveryStateAlreadyInCollisionIsAWitness) {
  const Scenario s = short_turn();
  const double r = s.collision_radius;
  const ZoneFile f = test_fixtures::zone_of(
      s, [&](const std::vector<double>& z) { return distance(z) - r; },
      [&](const std::vector<double>& z) { return distance(z) - r; });
  const TightnessResult t = measure_tightness(Zone(f), few_states());
  ASSERT_EQ(t.states.size(), 16u);
  for (const TightnessState& x : t.states) {
    EXPECT_LE(distance(x.state), r + 1e-9);
    EXPECT_TRUE(x.witnessed) << "state " << x.index;
    EXPECT_LE(x.best_value, 0);
    EXPECT_DOUBLE_EQ(x.raw_value, x.zone_value);  // no margin in the file
  }
  EXPECT_EQ(t.summary.witnessed + t.summary.leaving, 16);
  EXPECT_EQ(t.summary.raw_states, 16);
  EXPECT_EQ(t.summary.margin_states, 0);
  EXPECT_DOUBLE_EQ(t.summary.zone_fraction, zone_fraction(f.baseline));
  // The same states and verdicts on one thread.
  TightnessOptions one = few_states();
  one.threads = 1;
  const TightnessResult u = measure_tightness(Zone(f), one);
  for (std::size_t i = 0; i < t.states.size(); ++i) {
    EXPECT_EQ(u.states[i].state, t.states[i].state);
    EXPECT_EQ(u.states[i].witnessed, t.states[i].witnessed);
    EXPECT_EQ(u.states[i].best_value, t.states[i].best_value);
  }
}

// A zone of the states out of reach within the horizon: no plan can collide from any of them.
// The file's uniform margin splits them into the solve's set and the margin's part by value.
TEST(Tightness, NoStateOutOfReachIsAWitness) {
  Scenario s = short_turn();
  const double reach =
      s.collision_radius + (s.ego.speed_max + s.contender.speed_max) * s.horizon + 1;
  ZoneFile f = test_fixtures::zone_of(
      s, [&](const std::vector<double>& z) { return reach - distance(z); },
      [&](const std::vector<double>& z) { return reach - distance(z); });
  f.baseline_value_margin = {3, 0};  // as if the solve's set were 3 m smaller
  const TightnessResult t = measure_tightness(Zone(f), few_states());
  ASSERT_EQ(t.states.size(), 16u);
  std::int64_t raw = 0;
  for (const TightnessState& x : t.states) {
    EXPECT_GE(distance(x.state), reach - 1e-9);
    EXPECT_FALSE(x.witnessed) << "state " << x.index;
    EXPECT_GT(x.best_value, 0);
    EXPECT_DOUBLE_EQ(x.raw_value, x.zone_value + 3);
    raw += x.raw_value <= 0;
  }
  EXPECT_EQ(t.summary.witnessed, 0);
  EXPECT_EQ(t.summary.leaving, 0);
  EXPECT_EQ(t.summary.raw_states, raw);
  EXPECT_EQ(t.summary.margin_states, 16 - raw);
  EXPECT_EQ(t.summary.witnessed_lower_bound(), 0.0);
  std::vector<float> unlowered = f.baseline;
  for (float& v : unlowered) v += 3.0f;
  EXPECT_NEAR(t.summary.raw_fraction, zone_fraction(unlowered), 1e-12);
  EXPECT_LT(t.summary.raw_fraction, t.summary.zone_fraction);
}

TEST(Tightness, RefusesAnEmptyZoneAndNamesTheBadField) {
  const Scenario s = short_turn();
  const ZoneFile f = test_fixtures::zone_of(s, [](const std::vector<double>&) { return 1.0; });
  TightnessOptions o = few_states();
  o.dataset = ZoneDataset::Zone;
  o.states = 1;
  EXPECT_THROW(measure_tightness(Zone(f), o), std::runtime_error);
  o.search.pieces = 0;
  try {
    o.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TightnessOptions.search.pieces"), std::string::npos);
  }
}

}  // namespace
}  // namespace hjzones
