// Quantised zones (quantise.hpp, value_file.hpp): decoded values never above the float ones and
// within a code of them, the quantised zone containing the float zone between nodes for several
// margins, and quantised datasets surviving a file round trip exactly, bad ones refused.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "doc_snippets.hpp"
#include "hjzones/quantise.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/value_file.hpp"
#include "hjzones/zone.hpp"
#include "zone_fixtures.hpp"

namespace {

using namespace hjzones;
using test_fixtures::zone_of;

// Values like a zone's: most within metres of 0, a deep interior, a far exterior.
std::vector<float> zone_like_values(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> near(0, 3);
  std::uniform_real_distribution<double> far(-40000, 120);
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = float(i % 5 == 0 ? far(rng) : near(rng));
  v[0] = 0, v[1] = -0.0f, v[2] = 1e-30f;
  return v;
}

TEST(Quantise, DecodedValuesAreAtMostOneCodeBelow) {
  const std::vector<float> v = zone_like_values(20000, 3);
  for (int bits : {8, 16}) {
    const QuantiseOptions o{bits, 1.0};
    const QuantisedDataset q = quantise_towards_inside("value", v, o);
    for (std::size_t i = 0; i < v.size(); ++i) {
      const float d = decode_quantised(q.offset, q.step, q.scale, q.codes[i]);
      ASSERT_LE(d, v[i]) << bits << " bits, value " << v[i];
      // Within two codes (one from the floor, one from the slack) of V in asinh(V / scale).
      const double u = std::asinh(v[i] / q.scale);
      ASSERT_GE(d, q.scale * std::sinh(u - 2 * q.step) - 1e-6 * std::abs(v[i]) - 1e-6)
          << bits << " bits, value " << v[i];
    }
  }
  EXPECT_THROW(quantise_towards_inside("value", v, {12, 1.0}), std::invalid_argument);
  EXPECT_THROW(quantise_towards_inside("value", v, {8, 0.0}), std::invalid_argument);
}

// Between nodes too: wherever the float zone holds a state at margin m, the quantised one does.
TEST(Quantise, TheQuantisedZoneContainsTheFloatZone) {
  const Scenario turn = parse_scenario(
      "[scenario]\nmaneuver = \"turn\"\n"
      "[grid.x_R]\npoints = 6\nlower = -10.0\nupper = 10.0\n[grid.y_R]\npoints = 5\n"
      "lower = -6.0\nupper = 12.0\n[grid.psi_E]\npoints = 3\n[grid.psi_C]\npoints = 6\n"
      "[grid.v_E]\npoints = 3\n[grid.v_C]\npoints = 4\n",
      "quantised turn");
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0, 4);
  const ZoneFile exact = zone_of(
      turn, [&](const std::vector<double>&) { return noise(rng); }, false);
  for (int bits : {8, 16}) {
    const QuantisedDataset q = quantise_towards_inside("value", exact.zone, {bits, 1.0});
    ZoneFile coded = exact;
    for (std::size_t i = 0; i < q.codes.size(); ++i)
      coded.zone[i] = decode_quantised(q.offset, q.step, q.scale, q.codes[i]);
    const Zone f(exact), z(coded);
    std::uniform_real_distribution<double> u(0, 1);
    int inside = 0;
    for (int t = 0; t < 5000; ++t) {
      std::vector<double> x(f.axes().size());
      for (std::size_t k = 0; k < x.size(); ++k)
        x[k] = f.axes()[k].lower + u(rng) * (f.axes()[k].upper - f.axes()[k].lower);
      ASSERT_LE(z.value(x), f.value(x) + 1e-9) << t;
      for (double m : {0.0, 0.5, 2.0})
        if (f.verdict(x, m) == ZoneVerdict::Inside) {
          ++inside;
          ASSERT_EQ(z.verdict(x, m), ZoneVerdict::Inside) << t << " margin " << m;
        }
    }
    EXPECT_GT(inside, 1000);  // the check saw many inside states
  }
}

TEST(Quantise, DatasetsSurviveTheFileExactlyAndBadOnesAreRefused) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "hjzones_quantised.h5").string();
  ValueFileContents h;
  h.axes = {Axis{"x", "m", -1.0, 1.0, 40, false}, Axis{"y", "m", 0.0, 3.0, 50, false}};
  const std::vector<float> v = zone_like_values(2000, 5);
  const QuantisedDataset q8 = quantise_towards_inside("value", v, {8, 1.0});
  const QuantisedDataset q16 = quantise_towards_inside("baseline", v, {16, 2.0});
  write_value_file(path, h, std::vector<QuantisedDataset>{q8, q16});
  const ValueFileContents back = read_value_file_header(path);
  EXPECT_EQ(back.datasets, (std::vector<std::string>{"baseline", "value"}));
  EXPECT_EQ(back.quantised_bits.at("value"), 8);
  EXPECT_EQ(back.quantised_bits.at("baseline"), 16);
  for (const QuantisedDataset* q : {&q8, &q16}) {
    const std::vector<float> d = read_value_dataset(path, q->name);
    for (std::size_t i = 0; i < d.size(); ++i)
      ASSERT_EQ(d[i], decode_quantised(q->offset, q->step, q->scale, q->codes[i])) << i;
  }
  QuantisedDataset bad = q8;
  bad.codes[7] = 256;  // wider than 8 bits
  EXPECT_THROW(write_value_file(path, h, std::vector<QuantisedDataset>{bad}),
               std::invalid_argument);
  bad = q8;
  bad.step = 0;
  EXPECT_THROW(write_value_file(path, h, std::vector<QuantisedDataset>{bad}),
               std::invalid_argument);
  bad = q8;
  bad.bits = 12;
  EXPECT_THROW(write_value_file(path, h, std::vector<QuantisedDataset>{bad}),
               std::invalid_argument);
  EXPECT_EQ(read_value_dataset(path, "value").size(), 2000u);  // the file is unharmed
  std::remove(path.c_str());
}

// The h5py snippet in docs/file-format.md decodes a quantised file as hjzones does (to within
// one float32 rounding: numpy's sinh may differ from the C library's in the last bit).
TEST(Quantise, DocumentedPythonSnippetDecodesAsHjzones) {
  using namespace test_fixtures;
  if (!python_with_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py is not available";
  const std::string snippet = python_snippet(HJZONES_DOCS_DIR "/file-format.md", "# decode");
  ASSERT_FALSE(snippet.empty());
  const std::string dir = std::filesystem::temp_directory_path().string();
  const std::string path = dir + "/hjzones_decode.h5", script = dir + "/hjzones_decode.py";
  ValueFileContents h;
  h.axes = {Axis{"x", "m", -1.0, 1.0, 20, false}, Axis{"y", "m", 0.0, 3.0, 10, false}};
  const QuantisedDataset q = quantise_towards_inside("value", zone_like_values(200, 9), {8, 1.0});
  write_value_file(path, h, std::vector<QuantisedDataset>{q});
  const std::string out =
      run_python(snippet +
                     "import sys\nwith h5py.File(sys.argv[1], 'r') as f:\n"
                     "    print(' '.join(repr(float(v)) for v in decode(f['value']).ravel()))\n",
                 script, path);
  const std::vector<float> want = read_value_dataset(path, "value");
  std::istringstream in(out);
  std::size_t n = 0;
  for (double v; in >> v; ++n) {
    ASSERT_LT(n, want.size());
    EXPECT_LE(std::abs(v - want[n]), std::abs(want[n]) * 1.2e-7) << n;
  }
  EXPECT_EQ(n, want.size()) << out.substr(0, 300);
  std::remove(path.c_str());
  std::remove(script.c_str());
}

}  // namespace
