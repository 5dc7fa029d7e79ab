// The distributed zone computation against the one-process one on the three demo scenarios
// (shortened horizons, their grids and models as shipped), under mpirun with 1 to 4 ranks: the
// zone and the baseline bit for bit, for the fused and the swept convolution.
#include <array>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/resources.hpp"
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

// The per-rank memory limit: a plan over it in one process is refused before anything is
// allocated, and the same grid on several ranks, each planning less, runs under it.
TEST(DistributedZones, APlanOverThePerRankLimitInOneProcessRunsOnSeveralRanks) {
  if (test_comm->ranks() == 1) return;
  Scenario sc = demo("turn90_demo", 0.1);
  sc.axes[0].points *= 3;  // x_R: the arrays, not the process, set the figures
  ZoneOptions one;
  const ZonePlan single = plan_zone(sc, one);
  ZoneOptions split;
  split.comm = test_comm;
  std::array<double, 1> largest{plan_zone(sc, split).peak_bytes};
  test_comm->max_all(largest);
  EXPECT_LT(largest[0], 0.9 * single.peak_bytes);
  const double limit = double(peak_resident_bytes()) + (single.peak_bytes + largest[0]) / 2;
  one.memory_per_rank_bytes = split.memory_per_rank_bytes = limit;
  try {
    check_zone_plan(single, sc, one);
    ADD_FAILURE() << "a plan over the limit was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit"), std::string::npos) << e.what();
  }
  EXPECT_EQ(compute_zone(sc, split).summary.reason, StopReason::ReachedHorizon);
}

}  // namespace
}  // namespace hjzones
