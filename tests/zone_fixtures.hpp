// Zone files in memory for the query tests: the values of a function at a scenario's nodes.
#pragma once

#include <cstdint>
#include <vector>

#include "hjzones/grid.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/zone_file.hpp"

namespace hjzones::test_fixtures {

// A zone file whose zone values are f at the nodes and whose baseline values are
// baseline(f) (the zone lowered by 1 if not given; none if `with_baseline` is false).
template <class F, class B>
ZoneFile zone_of(const Scenario& s, F f, B baseline, bool with_baseline = true) {
  ZoneFile z;
  z.scenario = s;
  z.header.axes = s.axes;
  const std::vector<std::int64_t> stride = row_major_strides(s.axes);
  const std::int64_t n = point_count(s.axes);
  std::vector<double> x(s.axes.size());
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < s.axes.size(); ++k)
      x[k] = s.axes[k].coordinate(int(i / stride[k] % s.axes[k].points));
    z.zone.push_back(float(f(x)));
    if (with_baseline) z.baseline.push_back(float(baseline(x)));
  }
  return z;
}
template <class F>
ZoneFile zone_of(const Scenario& s, F f, bool with_baseline = true) {
  return zone_of(
      s, f, [&](const std::vector<double>& x) { return f(x) - 1; }, with_baseline);
}

}  // namespace hjzones::test_fixtures
