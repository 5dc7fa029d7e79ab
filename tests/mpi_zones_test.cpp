// The distributed zone computation against the one-process one on the three demo scenarios
// (shortened horizons, their grids and models as shipped), under mpirun with 1 to 4 ranks: the
// zone and the baseline bit for bit, for the fused and the swept convolution.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/slab.hpp"
#include "hjzones/zones.hpp"

namespace hjzones {

extern SlabComm* test_comm;

namespace {

Scenario demo(const std::string& name, double horizon) {
  Scenario sc = load_scenario(std::string(HJZONES_SCENARIO_DIR) + "/" + name + ".toml");
  sc.horizon = horizon;
  sc.solver.threads = 1;
  return sc;
}

void expect_same_zone_on_every_rank_count(const Scenario& sc, ConvolutionMethod method) {
  ZoneOptions one;
  one.method = method;
  one.baseline = true;
  ZoneValues single;
  if (test_comm->rank() == 0) single = compute_zone(sc, one);
  ZoneOptions split = one;
  split.comm = test_comm;
  const ZoneValues parts = compute_zone(sc, split);
  EXPECT_EQ(parts.summary.reason, StopReason::ReachedHorizon);
  if (test_comm->rank() != 0) {
    EXPECT_TRUE(parts.zone.empty() && parts.baseline.empty());
    return;
  }
  EXPECT_EQ(parts.summary.zone.steps, single.summary.zone.steps);
  EXPECT_EQ(parts.summary.baseline.steps, single.summary.baseline.steps);
  ASSERT_EQ(parts.zone.size(), single.zone.size());
  ASSERT_EQ(parts.baseline.size(), single.baseline.size());
  EXPECT_EQ(0, std::memcmp(parts.zone.data(), single.zone.data(), 4 * single.zone.size()));
  EXPECT_EQ(0, std::memcmp(parts.baseline.data(), single.baseline.data(), 4 * single.zone.size()));
  EXPECT_GT(zone_fraction(single.zone), 0.0);  // not a trivial comparison
}

TEST(DistributedZones, LaneChangeDemoMatchesOneProcessBitForBit) {
  expect_same_zone_on_every_rank_count(demo("lane_change_demo", 0.15), ConvolutionMethod::Fused);
}

TEST(DistributedZones, TurnDemoWithItsFreeBaselineMatchesOneProcessBitForBit) {
  expect_same_zone_on_every_rank_count(demo("turn90_demo", 0.15), ConvolutionMethod::Fused);
}

TEST(DistributedZones, EmergencyStopDemoSweptMatchesOneProcessBitForBit) {
  Scenario sc = demo("emergency_stop_demo", 0.2);
  sc.sweep_collision_times = 3;
  expect_same_zone_on_every_rank_count(sc, ConvolutionMethod::Sweep);
}

// A plan one rank refuses is refused on every rank, before any of them starts (none waits for
// the others in a collective).
TEST(DistributedZones, AFieldRefusedOnOneRankIsRefusedOnAll) {
  Scenario sc = demo("lane_change_demo", 0.6);
  if (test_comm->rank() == test_comm->ranks() - 1) sc.solver.step_limit = 1;
  ZoneOptions opt;
  opt.comm = test_comm;
  EXPECT_ANY_THROW(compute_zone(sc, opt));
}

}  // namespace
}  // namespace hjzones
