// Zone queries (zone.hpp): exact on multilinear functions, the same as the reference
// interpolation (interpolate.hpp) on random values, periodic wrap, the off-grid answer, batches
// equal to single queries for any thread count, and bad files refused with a message.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/interpolate.hpp"
#include "hjzones/maneuvers.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/value_file.hpp"
#include "hjzones/zone.hpp"
#include "hjzones/zone_file.hpp"
#include "zone_fixtures.hpp"

namespace {

using namespace hjzones;
using test_fixtures::zone_of;
constexpr double pi = std::numbers::pi;

// A turn scenario on a small grid: x_R, y_R, psi_E, psi_C (periodic), v_E, v_C.
Scenario small_turn() {
  return parse_scenario(
      "[scenario]\nmaneuver = \"turn\"\n"
      "[grid.x_R]\npoints = 5\nlower = -10.0\nupper = 10.0\n"
      "[grid.y_R]\npoints = 4\nlower = -6.0\nupper = 12.0\n"
      "[grid.psi_E]\npoints = 3\n[grid.psi_C]\npoints = 6\n"
      "[grid.v_E]\npoints = 3\n[grid.v_C]\npoints = 4\n",
      "small turn");
}

// A function linear in every coordinate but the periodic one (index 3), where it is constant.
double multilinear(const std::vector<double>& x) {
  return 0.5 + 0.1 * x[0] - 0.2 * x[1] + 0.3 * x[2] + 0.05 * x[4] - 0.02 * x[5] +
         0.01 * x[0] * x[1] - 0.004 * x[0] * x[1] * x[4] + 0.03 * x[2] * x[5];
}

std::vector<double> random_state(const std::vector<Axis>& axes, std::mt19937_64& rng) {
  std::vector<double> x;
  for (const Axis& a : axes) x.push_back(std::uniform_real_distribution(a.lower, a.upper)(rng));
  return x;
}

TEST(ZoneQuery, ExactOnMultilinearFunctions) {
  const Zone z(zone_of(small_turn(), multilinear));
  std::mt19937_64 rng(3);
  for (int t = 0; t < 500; ++t) {
    const std::vector<double> x = random_state(z.axes(), rng);
    ASSERT_NEAR(z.value(x), multilinear(x), 2e-6) << t;
    ASSERT_NEAR(z.value(x, ZoneDataset::Baseline), multilinear(x) - 1, 2e-6) << t;
  }
  // At the box's corners and faces, on the nodes.
  std::vector<double> lo, hi;
  for (const Axis& a : z.axes())
    lo.push_back(a.lower), hi.push_back(a.periodic ? a.lower : a.upper);
  EXPECT_NEAR(z.value(lo), multilinear(lo), 1e-6);
  EXPECT_NEAR(z.value(hi), multilinear(hi), 1e-6);
}

// The fast kernel against the slow reference on random values, for the 6D turn and the 7D lane
// change grids.
TEST(ZoneQuery, MatchesTheReferenceInterpolation) {
  const Scenario lane = parse_scenario(
      "[scenario]\nmaneuver = \"lane_change\"\n[grid.x_R]\npoints = 4\n[grid.y_E]\npoints = 3\n"
      "[grid.y_C]\npoints = 4\n[grid.psi_E]\npoints = 3\n[grid.psi_C]\npoints = 5\n"
      "[grid.v_E]\npoints = 3\n[grid.v_C]\npoints = 3\n",
      "small lane change");
  for (const Scenario& s : {small_turn(), lane}) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-3, 3);
    const Zone z(zone_of(
        s, [&](const std::vector<double>&) { return u(rng); }, false));
    for (int t = 0; t < 300; ++t) {
      const std::vector<double> x = random_state(z.axes(), rng);
      ASSERT_NEAR(z.value(x), interpolate(z.axes(), z.values(), x), 1e-12) << t;
    }
  }
}

TEST(ZoneQuery, PeriodicAxesWrap) {
  const Zone z(zone_of(small_turn(), [](const std::vector<double>& x) { return x[3]; }));
  const Axis& psi = z.axes()[3];  // nodes at -pi + i pi / 3
  std::vector<double> x = {1, 2, 0.5, 0, 4, 5};
  for (double a : {-3.0, -0.4, 0.0, 1.3, 3.1}) {
    x[3] = a;
    const double v = z.value(x);
    for (int k : {-2, -1, 1, 3}) {
      x[3] = a + 2 * pi * k;
      ASSERT_NEAR(z.value(x), v, 1e-9) << a << " " << k;
    }
  }
  // Between the last node (2 pi / 3) and the first (-pi, wrapped to pi): linear between their
  // values, not extrapolated.
  x[3] = psi.coordinate(psi.points - 1) + 0.25 * psi.spacing();
  EXPECT_NEAR(z.value(x), 0.75 * psi.coordinate(psi.points - 1) + 0.25 * psi.lower, 1e-6);
}

// Far beyond its range a periodic coordinate holds no angle: off the grid, in the batch and the
// reference interpolation alike, from max_periodic_wraps periods on (it crashed at 1e25 and
// extrapolated at 3e18); nearer, it wraps.
TEST(ZoneQuery, PeriodicCoordinatesFarOutAreOffTheGrid) {
  const Zone z(zone_of(small_turn(), [](const std::vector<double>& x) { return x[3]; }));
  const Axis& psi = z.axes()[3];
  const double period = psi.upper - psi.lower;
  std::vector<double> x = {1, 2, 0.5, 0.3, 4, 5};
  const double v = z.value(x);
  x[3] = 0.3 + period * (max_periodic_wraps - 2);
  EXPECT_NEAR(z.value(x), v, 1e-6);  // the double's rounding at 2^20 periods: 1e-9 rad
  EXPECT_NEAR(interpolate(z.axes(), z.values(), x), v, 1e-6);
  for (double far : {0.3 + period * (max_periodic_wraps + 2), -3e18, 3e18, 1e25, -1e300}) {
    x[3] = far;
    EXPECT_TRUE(std::isnan(z.value(x))) << far;
    EXPECT_EQ(z.off_grid_axis(x), 3) << far;
    EXPECT_THROW(interpolate(z.axes(), z.values(), x), std::out_of_range) << far;
    std::vector<double> batch;
    for (int i = 0; i < 5000; ++i) batch.insert(batch.end(), x.begin(), x.end());
    std::vector<double> out(5000);
    z.value(batch, out);
    EXPECT_TRUE(std::isnan(out[0]) && std::isnan(out[4999])) << far;
  }
}

// Arguments that would make nonsense of a query are refused: a margin that is not finite (NaN
// or -inf put every state outside), a thread count outside [0, max_threads] (libgomp crashed).
TEST(ZoneQuery, NonsenseArgumentsAreRefused) {
  const Zone z(zone_of(small_turn(), [](const std::vector<double>&) { return -1.0; }));
  const std::vector<double> x = {0, 0, 0.5, 0, 5, 5};
  std::vector<double> states;
  for (int i = 0; i < 5000; ++i) states.insert(states.end(), x.begin(), x.end());
  std::vector<double> values(5000);
  std::vector<ZoneVerdict> verdicts(5000);
  for (double m : {std::nan(""), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(z.verdict(x, m), std::invalid_argument) << m;
    EXPECT_THROW(z.verdict(states, verdicts, m), std::invalid_argument) << m;
  }
  for (int threads : {-1, max_threads + 1, 100000}) {
    EXPECT_THROW(z.value(states, values, ZoneDataset::Zone, threads), std::invalid_argument);
    EXPECT_THROW(z.verdict(states, verdicts, 0, ZoneDataset::Zone, threads), std::invalid_argument);
  }
  QueryCsvOptions o;
  o.margin = std::nan("");
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(ZoneQuery, OffTheGridIsADistinctAnswer) {
  const Zone z(zone_of(small_turn(), [](const std::vector<double>&) { return -1.0; }));
  std::vector<double> x = {0, 0, 0.5, 0, 5, 5};
  EXPECT_EQ(z.verdict(x), ZoneVerdict::Inside);
  EXPECT_EQ(z.verdict(x, -2.0), ZoneVerdict::Outside);
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [axis, coordinate] :
       std::vector<std::pair<int, double>>{{0, 10.5},
                                           {1, -6.01},
                                           {2, 2.5},
                                           {4, 10.2},
                                           {5, -0.1},
                                           {0, inf},
                                           {3, inf},
                                           {1, std::numeric_limits<double>::quiet_NaN()}}) {
    std::vector<double> y = x;
    y[std::size_t(axis)] = coordinate;
    EXPECT_TRUE(std::isnan(z.value(y))) << axis << " " << coordinate;
    EXPECT_EQ(z.verdict(y), ZoneVerdict::OffGrid) << axis << " " << coordinate;
    EXPECT_EQ(z.off_grid_axis(y), axis) << axis << " " << coordinate;
  }
  EXPECT_EQ(z.off_grid_axis(x), -1);
  x[0] = 10;  // on the face: inside the box
  EXPECT_EQ(z.off_grid_axis(x), -1);
  EXPECT_EQ(z.verdict(x), ZoneVerdict::Inside);
  EXPECT_THROW(z.value(std::vector<double>{0, 0}), std::invalid_argument);
  EXPECT_EQ(to_string(ZoneVerdict::OffGrid), "off_grid");
}

// Small batches are answered in order, large ones (from 4096 states) in the order of their cells:
// both equal the single queries, for any thread count.
TEST(ZoneQuery, BatchesEqualSingleQueriesForAnyThreadCount) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  const Zone z(zone_of(small_turn(), [&](const std::vector<double>&) { return u(rng); }));
  for (const int count : {1000, 20000}) {
    std::vector<double> states;
    for (int t = 0; t < count; ++t)
      for (double c : random_state(z.axes(), rng)) states.push_back(c * (t % 97 == 0 ? 3 : 1));
    const std::size_t n = states.size() / 6;
    std::vector<double> one(n), two(n), three(n);
    z.value(states, one, ZoneDataset::Baseline, 1);
    z.value(states, two, ZoneDataset::Baseline, 2);
    z.value(states, three, ZoneDataset::Baseline, 3);
    std::vector<ZoneVerdict> verdicts(n);
    z.verdict(states, verdicts, 0.5, ZoneDataset::Baseline, 2);
    int off = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::span<const double> x(&states[i * 6], 6);
      const double v = z.value(x, ZoneDataset::Baseline);
      ASSERT_TRUE(std::isnan(v) ? std::isnan(one[i]) && std::isnan(two[i]) && std::isnan(three[i])
                                : one[i] == v && two[i] == v && three[i] == v)
          << count << " states, " << i;
      ASSERT_EQ(verdicts[i], z.verdict(x, 0.5, ZoneDataset::Baseline)) << i;
      off += verdicts[i] == ZoneVerdict::OffGrid;
    }
    EXPECT_GT(off, 0);  // the scaled states left the box
    std::vector<double> wrong(n + 1);
    EXPECT_THROW(z.value(states, wrong), std::invalid_argument);
  }
}

// A file that is truncated, corrupt, lies about its maneuver or holds a NaN is refused with a
// message naming it; so is a baseline query on a file without one.
TEST(ZoneQuery, BadFilesAreRefusedWithAMessage) {
  const Scenario s = small_turn();
  const std::string dir = ::testing::TempDir();
  const std::string good = dir + "/hjzones_query_good.h5";
  ZoneValues v{zone_of(s, multilinear).zone, {}, GridBlock::whole(s.axes), {}};
  write_zone_file(good, s, "small.toml", ZoneOptions{}, v);
  const Zone z(good);
  EXPECT_FALSE(z.has_baseline());
  EXPECT_THROW(z.value(std::vector<double>(6, 0.0), ZoneDataset::Baseline), std::invalid_argument);

  auto expect_refused = [](const std::string& path, const std::string& words) {
    try {
      Zone bad(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(words), std::string::npos) << what;
    }
  };
  const std::string cut = dir + "/hjzones_query_cut.h5";
  std::filesystem::copy_file(good, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, std::filesystem::file_size(good) / 2);
  expect_refused(cut, "");
  const std::string noise = dir + "/hjzones_query_noise.h5";
  {
    std::FILE* f = std::fopen(noise.c_str(), "wb");
    for (int i = 0; i < 4096; ++i) std::fputc((i * 131) & 0xff, f);
    std::fclose(f);
  }
  expect_refused(noise, "");

  const std::string nan = dir + "/hjzones_query_nan.h5";
  v.zone[17] = std::numeric_limits<float>::quiet_NaN();
  write_zone_file(nan, s, "small.toml", ZoneOptions{}, v);
  expect_refused(nan, "non-finite");

  const std::string lying = dir + "/hjzones_query_lying.h5";
  ValueFileContents h = read_value_file_header(good);
  h.datasets.clear();
  h.attributes[zone_file::maneuver_attribute] = "lane_change";
  const ZoneFile back = read_zone_file(good);
  write_value_file(lying, h, {{zone_file::value_dataset, back.zone}});
  expect_refused(lying, "maneuver");
  for (const std::string& p : {good, cut, noise, nan, lying}) std::remove(p.c_str());
}

// World poses to the zone's coordinates: the maneuver's own conversion; in the lane frame an
// object 12 m straight ahead of an ego on the lane's centre line, both along the lane, sits at
// x_R = 12, y_E = y_C = 0 with both headings 0.
TEST(ZoneQuery, JointStateIsTheManeuversConversion) {
  const Zone turn(zone_of(small_turn(), multilinear, false));
  const Pose ego{3, -2, 0.4, 8}, object{10, 5, -1.0, 6};
  const Frame rail{1, -3, 0.3};
  const auto expected =
      std::get<maneuvers::Turn>(turn.scenario().maneuver).joint_state(ego, object, rail);
  const std::vector<double> z = turn.joint_state(ego, object, rail);
  ASSERT_EQ(z.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(z[k], expected[k]) << k;

  const Scenario lane = parse_scenario(
      "[scenario]\nmaneuver = \"lane_change\"\n[grid.x_R]\npoints = 4\n[grid.y_E]\npoints = 3\n"
      "[grid.y_C]\npoints = 4\n[grid.psi_E]\npoints = 3\n[grid.psi_C]\npoints = 5\n"
      "[grid.v_E]\npoints = 3\n[grid.v_C]\npoints = 3\n",
      "small lane change");
  const Zone lc(zone_of(
      lane, [](const std::vector<double>&) { return 0.0; }, false));
  const Frame road{100, 50, pi / 2};  // the lane runs north
  const std::vector<double> ahead =
      lc.joint_state({100, 60, pi / 2, 10}, {100, 72, pi / 2, 7}, road);
  const std::vector<double> expected_lc = {12, 0, 0, 0, 0, 10, 7};
  ASSERT_EQ(ahead.size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) EXPECT_NEAR(ahead[k], expected_lc[k], 1e-12) << k;
}

// The CSV form of a batch: columns found by name in any order, the values those of Zone::value,
// the verdicts by the margin, off-grid rows with an empty value; a missing column or a bad
// number named with its file, row and column.
TEST(ZoneQuery, CsvBatchesMatchTheQueries) {
  const Zone z(zone_of(small_turn(), multilinear));
  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/hjzones_states.csv", out = dir + "/hjzones_answers.csv";
  {
    std::FILE* f = std::fopen(in.c_str(), "w");
    std::fprintf(f, "note,v_C,v_E,psi_C,psi_E,y_R,x_R\n");
    std::fprintf(f, "a,3,4,0.5,0.2,1,2\r\nb,1,9,-2,1.5,-5,-9.5\nc,3,4,0.5,0.2,1,20\n");  // CRLF too
    std::fclose(f);
  }
  QueryCsvOptions o;
  o.datasets = {ZoneDataset::Zone, ZoneDataset::Baseline};
  o.margin = 0.25;
  EXPECT_EQ(query_csv(z, in, out, o), 3);
  std::FILE* f = std::fopen(out.c_str(), "r");
  char line[512];
  ASSERT_TRUE(std::fgets(line, sizeof line, f));
  EXPECT_STREQ(line, "x_R,y_R,psi_E,psi_C,v_E,v_C,value,verdict,baseline_value,baseline_verdict\n");
  for (const std::vector<double>& x :
       {std::vector<double>{2, 1, 0.2, 0.5, 4, 3}, std::vector<double>{-9.5, -5, 1.5, -2, 9, 1}}) {
    ASSERT_TRUE(std::fgets(line, sizeof line, f));
    double c[8];
    char verdict[32], baseline_verdict[32];
    ASSERT_EQ(std::sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%31[^,],%lf,%31s", &c[0], &c[1], &c[2],
                          &c[3], &c[4], &c[5], &c[6], verdict, &c[7], baseline_verdict),
              10)
        << line;
    for (int k = 0; k < 6; ++k) EXPECT_EQ(c[k], x[std::size_t(k)]);
    EXPECT_NEAR(c[6], z.value(x), 1e-7);
    EXPECT_NEAR(c[7], z.value(x, ZoneDataset::Baseline), 1e-7);
    EXPECT_EQ(verdict, to_string(z.verdict(x, 0.25)));
    EXPECT_EQ(baseline_verdict, to_string(z.verdict(x, 0.25, ZoneDataset::Baseline)));
  }
  ASSERT_TRUE(std::fgets(line, sizeof line, f));
  EXPECT_STREQ(line, "20,1,0.2,0.5,4,3,,off_grid,,off_grid\n");
  std::fclose(f);

  auto expect_error = [&](const char* text, const std::string& words) {
    std::FILE* g = std::fopen(in.c_str(), "w");
    std::fputs(text, g);
    std::fclose(g);
    try {
      query_csv(z, in, out);
      ADD_FAILURE() << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect_error("x_R,y_R,psi_E,psi_C,v_E\n1,2,3,4,5\n", "hjzones_states.csv:1: no column 'v_C'");
  expect_error("x_R,y_R,psi_E,psi_C,v_E,v_C\n1,2,3,4,5,6\n1,2,x,4,5,6\n",
               "hjzones_states.csv:3: column 'psi_E': not a number: 'x'");
  std::remove(in.c_str());
  std::remove(out.c_str());
}

}  // namespace
