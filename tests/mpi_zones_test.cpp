// The distributed zone computation against the one-process one on the three demo scenarios
// (shortened horizons, their grids and models as shipped), under mpirun with 1 to 4 ranks: each
// rank's block of the zone and the baseline bit for bit, for the fused and the swept
// convolution, and the zone file the ranks write together equal to the one process's.
#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "grid_samples.hpp"
#include "hjzones/resources.hpp"
#include "hjzones/slab.hpp"
#include "hjzones/zone_file.hpp"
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

void expect_same_zone_on_every_rank_count(const Scenario& sc, ConvolutionMethod method,
                                          const std::string& name) {
  ZoneOptions one;
  one.method = method;
  one.baseline = true;
  // The one process's zone, computed once (on rank 0) and read back by every rank from its file.
  const std::string dir = ::testing::TempDir(), ranks = std::to_string(test_comm->ranks());
  const std::string one_path = dir + "/hjzones_mpi_" + name + "_one_np" + ranks + ".h5";
  ZoneSummary single_summary;
  if (test_comm->rank() == 0) {
    const ZoneValues single = compute_zone(sc, one);
    single_summary = single.summary;
    write_zone_file(one_path, sc, name, one, single);
  }
  check_on_all_ranks(test_comm, [] {});  // the file is written before any rank reads it
  const ZoneFile single = read_zone_file(one_path);
  ZoneOptions split = one;
  split.comm = test_comm;
  const ZoneValues parts = compute_zone(sc, split);
  EXPECT_EQ(parts.summary.reason, StopReason::ReachedHorizon);
  if (test_comm->rank() == 0) {
    EXPECT_EQ(parts.summary.zone.steps, single_summary.zone.steps);
    EXPECT_EQ(parts.summary.baseline.steps, single_summary.baseline.steps);
  }
  // The ranks' blocks tile the grid, each holding only its own nodes.
  EXPECT_EQ(std::int64_t(parts.zone.size()), parts.block.points(sc.axes));
  std::array<std::int64_t, 1> held{std::int64_t(parts.zone.size())};
  test_comm->sum_all(held);
  EXPECT_EQ(held[0], std::int64_t(single.zone.size()));
  const std::vector<float> zone = test_fixtures::block_of(single.zone, sc.axes, parts.block);
  const std::vector<float> baseline =
      test_fixtures::block_of(single.baseline, sc.axes, parts.block);
  ASSERT_EQ(parts.zone.size(), zone.size());
  ASSERT_EQ(parts.baseline.size(), baseline.size());
  EXPECT_EQ(0, std::memcmp(parts.zone.data(), zone.data(), 4 * zone.size()));
  EXPECT_EQ(0, std::memcmp(parts.baseline.data(), baseline.data(), 4 * zone.size()));
  EXPECT_GT(zone_fraction(single.zone), 0.0);  // not a trivial comparison

  // A path refused on one rank (rank 0 checks the output) is refused on all, none left waiting.
  if (test_comm->ranks() > 1) {
    EXPECT_THROW(write_zone_file(dir + "/no/such/dir/z.h5", sc, name, split, parts), RanksRefused);
  }
  // The file the ranks write together, read back: the one process's values.
  const std::string path = dir + "/hjzones_mpi_" + name + "_np" + ranks + ".h5";
  write_zone_file(path, sc, name, split, parts);
  if (test_comm->rank() == 0) {
    const ZoneFile f = read_zone_file(path);
    EXPECT_TRUE(f.zone == single.zone);
    EXPECT_TRUE(f.baseline == single.baseline);
  }
  check_on_all_ranks(test_comm, [] {});  // every rank has read the one process's file
  if (test_comm->rank() == 0) std::remove(path.c_str()), std::remove(one_path.c_str());
}

TEST(DistributedZones, LaneChangeDemoMatchesOneProcessBitForBit) {
  expect_same_zone_on_every_rank_count(demo("lane_change_demo", 0.15), ConvolutionMethod::Fused,
                                       "lane_change");
}

TEST(DistributedZones, TurnDemoWithItsFreeBaselineMatchesOneProcessBitForBit) {
  expect_same_zone_on_every_rank_count(demo("turn90_demo", 0.15), ConvolutionMethod::Fused, "turn");
}

TEST(DistributedZones, EmergencyStopDemoSweptMatchesOneProcessBitForBit) {
  Scenario sc = demo("emergency_stop_demo", 0.2);
  sc.sweep_collision_times = 3;
  expect_same_zone_on_every_rank_count(sc, ConvolutionMethod::Sweep, "stop");
}

// y_E, the first storage axis, of 3 nodes (an axis' fewest): on 2 ranks the second, y_C, alone is
// cut, on 4 both (2 x 2), for the zone and for the baseline lifted onto it.
TEST(DistributedZones, EmergencyStopDemoWithAShortFirstAxisCutsTheSecondToo) {
  std::ifstream in(std::string(HJZONES_SCENARIO_DIR) + "/emergency_stop_demo.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string y_E = "[grid.y_E]", points = "points = 5";
  const std::size_t at = text.find(points, text.find(y_E));
  ASSERT_NE(text.find(y_E), std::string::npos);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, points.size(), "points = 3");  // the file a zone records is this text
  Scenario sc = parse_scenario(text, "emergency_stop_short.toml");
  sc.horizon = 0.2;
  sc.solver.threads = 1;
  expect_same_zone_on_every_rank_count(sc, ConvolutionMethod::Fused, "stop_short");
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

// The ranks' plans summed over their machine (mpirun here starts every rank on this one): its
// ranks counted, and the sum between the ranks' arrays summed and those plus what each process
// holds (the check on the sum: tests/guards_test.cpp).
TEST(DistributedZones, ThePlanSumsTheRanksThatShareTheMachine) {
  const Scenario sc = demo("turn90_demo", 0.1);
  ZoneOptions split;
  split.comm = test_comm;
  const ZonePlan p = plan_zone(sc, split);
  std::array<double, 1> resident{double(peak_resident_bytes())};  // the largest rank's
  test_comm->max_all(resident);
  std::array<std::int64_t, 1> arrays{std::int64_t(p.peak_bytes)};
  test_comm->sum_all(arrays);
  if (test_comm->ranks() == 1) {
    EXPECT_EQ(p.machine_ranks, 1);
    return;
  }
  EXPECT_EQ(p.machine_ranks, test_comm->ranks());
  EXPECT_GE(p.machine_peak_bytes, double(arrays[0]));
  EXPECT_LE(p.machine_peak_bytes, double(arrays[0]) + test_comm->ranks() * (resident[0] + 1));
  EXPECT_NE(p.report().find(fmt::format("for the {} on this machine", test_comm->ranks())),
            std::string::npos)
      << p.report();
}

}  // namespace
}  // namespace hjzones
