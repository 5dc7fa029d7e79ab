// The instruments on the ranks of a distributed job against one process: the protocol
// (verify_zone) and the search (falsify_zone) split their items round robin and gather them, so
// every rank must return the one process's trials, searched states and counterexamples, field
// for field. Run under mpirun on 2 and 4 ranks with the zone tests; the one process's run is
// rank 0's, which compares.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/resources.hpp"
#include "hjzones/slab.hpp"
#include "hjzones/verification.hpp"
#include "hjzones/verification_jobs.hpp"
#include "hjzones/zone.hpp"
#include "hjzones/zone_file.hpp"
#include "hjzones/zones.hpp"

namespace hjzones {

extern SlabComm* test_comm;

namespace {

// The emergency stop demo at 1.5 s without its margin, written by rank 0 (under `name`) and
// opened by every rank: a zone with misses, so that every trial class and counterexamples occur.
std::string zone_file_with_misses(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/hjzones_mpi_" + name + "_np" +
                           std::to_string(test_comm->ranks()) + ".h5";
  if (test_comm->rank() == 0) {
    Scenario sc = load_scenario(std::string(HJZONES_SCENARIO_DIR) + "/emergency_stop_demo.toml");
    sc.horizon = 1.5;
    sc.value_margin = 0;
    sc.value_margin_per_clearance = 0;
    sc.solver.threads = 1;
    const ZoneOptions options;
    write_zone_file(path, sc, "emergency_stop", options, compute_zone(sc, options));
  }
  check_on_all_ranks(test_comm, [] {});  // the file is written before any rank opens it
  return path;
}
Zone zone_with_misses() {
  const std::string path = zone_file_with_misses("verification");
  Zone zone(path);
  check_on_all_ranks(test_comm, [] {});  // every rank has read it
  if (test_comm->rank() == 0) std::remove(path.c_str());
  return zone;
}

TEST(DistributedZones, TheProtocolOnTheRanksReturnsTheOneProcessTrials) {
  const Zone zone = zone_with_misses();
  VerifyOptions options;
  options.trials = 300;
  options.headings = 2, options.ego_speeds = 2, options.contender_speeds = 2;
  options.threads = 1;
  const VerifyResult split = verify_zone(zone, options, {}, {}, test_comm);
  if (test_comm->rank() != 0) return;
  const VerifyResult one = verify_zone(zone, options);
  ASSERT_EQ(split.trials.size(), one.trials.size());
  for (std::size_t i = 0; i < one.trials.size(); ++i) {
    const Trial &a = one.trials[i], &b = split.trials[i];
    ASSERT_EQ(a.index, b.index);
    ASSERT_EQ(a.state, b.state);
    ASSERT_EQ(a.zone_value, b.zone_value);
    ASSERT_EQ(a.observed, b.observed) << "trial " << i;
    ASSERT_EQ(a.profile, b.profile);
    ASSERT_EQ(a.steering, b.steering);
    ASSERT_EQ(a.value, b.value);
    ASSERT_EQ(a.closest_distance, b.closest_distance);
    ASSERT_EQ(a.closest_time, b.closest_time);
    ASSERT_EQ(a.completing_runs, b.completing_runs);
    ASSERT_EQ(a.at_box_face, b.at_box_face);
    ASSERT_EQ(a.leaving_axis, b.leaving_axis);
  }
  EXPECT_EQ(split.summary.counts, one.summary.counts);
  EXPECT_EQ(split.summary.false_negative_max, one.summary.false_negative_max);
  // Not a trivial comparison: the zone has misses, and collisions inside it.
  EXPECT_GT(one.summary.counts[int(TrialClass::FalseNegative)], 0);
  EXPECT_GT(one.summary.counts[int(TrialClass::TruePositive)], 0);
}

TEST(DistributedZones, TheSearchOnTheRanksReturnsTheOneProcessCounterexamples) {
  const Zone zone = zone_with_misses();
  FalsifyOptions options;
  options.states = 40;
  options.search.evaluations = 200;
  options.threads = 1;
  const FalsifyResult split = falsify_zone(zone, options, {}, test_comm);
  if (test_comm->rank() != 0) return;
  const FalsifyResult one = falsify_zone(zone, options);
  ASSERT_EQ(split.searched.size(), one.searched.size());
  for (std::size_t i = 0; i < one.searched.size(); ++i) {
    const SearchedState &a = one.searched[i], &b = split.searched[i];
    ASSERT_EQ(a.index, b.index);
    ASSERT_EQ(a.state, b.state);
    ASSERT_EQ(a.zone_value, b.zone_value);
    ASSERT_EQ(a.best_value, b.best_value) << "state " << i;
    ASSERT_EQ(a.counterexample, b.counterexample);
    ASSERT_EQ(a.evaluations, b.evaluations);
  }
  ASSERT_EQ(split.counterexamples.size(), one.counterexamples.size());
  for (std::size_t i = 0; i < one.counterexamples.size(); ++i) {
    const Counterexample &a = one.counterexamples[i], &b = split.counterexamples[i];
    ASSERT_EQ(a.index, b.index);
    ASSERT_EQ(a.inputs, b.inputs);
    ASSERT_EQ(a.leaving_axis, b.leaving_axis);
    ASSERT_EQ(a.value.value, b.value.value);
  }
  EXPECT_GT(one.counterexamples.size(), 0u);
}

// Rank 0 writes a job's files, so it alone checks their paths: every rank probing the same
// OUT.tmp at once found another's probe there now and then ("File exists"). Here the other ranks
// are handed paths in a folder that does not exist, which they would refuse.
TEST(DistributedZones, TheJobsOutputsAreCheckedAndWrittenByRankZeroAlone) {
  const std::string zone = zone_file_with_misses("outputs");
  const bool zero = test_comm->rank() == 0;
  const std::string dir = zero ? ::testing::TempDir() : ::testing::TempDir() + "/no such folder";
  const std::string tag = "/hjzones_mpi_outputs_np" + std::to_string(test_comm->ranks());
  auto few_states = [](auto& options) {  // falsify's and tightness's options alike
    options.states = 4;
    options.search.evaluations = 100;
    options.threads = 1;
  };
  VerifyJob verify;
  verify.zone = zone, verify.csv = dir + tag + ".trials.csv", verify.comm = test_comm;
  verify.options.trials = 24;
  verify.options.threads = 1;
  EXPECT_NO_THROW(run_verify_job(verify));
  FalsifyJob falsify;
  falsify.zone = zone, falsify.csv = dir + tag + ".searched.csv", falsify.comm = test_comm;
  few_states(falsify.options);
  EXPECT_NO_THROW(run_falsify_job(falsify));
  TightnessJob tightness;
  tightness.zone = zone, tightness.csv = dir + tag + ".drawn.csv", tightness.comm = test_comm;
  few_states(tightness.options);
  EXPECT_NO_THROW(run_tightness_job(tightness));
  CalibrationJob calibrate;
  calibrate.zone = zone, calibrate.out = dir + tag + ".calibrated.h5", calibrate.comm = test_comm;
  calibrate.options.verify = verify.options;
  calibrate.options.falsify = falsify.options;
  calibrate.options.confirm_states = falsify.options.states;
  calibrate.options.max_rounds = 2;
  EXPECT_NO_THROW(run_calibration_job(calibrate));
  check_on_all_ranks(test_comm, [] {});  // every rank is done with the files
  if (!zero) return;
  for (const std::string& file : {verify.csv, falsify.csv, tightness.csv}) {
    EXPECT_TRUE(std::filesystem::exists(file)) << file;
    std::remove(file.c_str());
  }
  for (const std::string& file : {calibrate.out, calibrate.out + ".rounds.csv"})
    std::remove(file.c_str());
  std::remove(zone.c_str());
}

}  // namespace
}  // namespace hjzones
