#include "hjzones/zone.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "hjzones/aligned_array.hpp"
#include "hjzones/maneuvers.hpp"

namespace hjzones {

std::string_view to_string(ZoneVerdict v) {
  constexpr std::string_view names[] = {"inside", "outside", "off_grid"};
  return names[int(v)];
}

ZoneVerdict verdict_of(double v, double margin) {
  return std::isnan(v) ? ZoneVerdict::OffGrid
                       : (v <= margin ? ZoneVerdict::Inside : ZoneVerdict::Outside);
}

void check_margin(double margin, std::string_view what) {
  if (!std::isfinite(margin))
    throw std::invalid_argument(fmt::format("{} = {} must be a finite number (m)", what, margin));
}

Zone::Zone(const std::string& path) : Zone(read_zone_file(path)) {}

Zone::Zone(ZoneFile file) : file_(std::move(file)), grid_(file_.scenario.axes, "zone") {
  const std::size_t n = std::size_t(grid_.points());
  auto check = [&](const std::vector<float>& v, const char* what, bool optional) {
    if (optional && v.empty()) return;
    if (v.size() != n)
      throw std::invalid_argument(
          fmt::format("zone: the {} holds {} values for a grid of {} points", what, v.size(), n));
    if (!std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); }))
      throw std::invalid_argument(fmt::format("zone: the {} holds a non-finite value", what));
  };
  check(file_.zone, "zone", false);
  check(file_.baseline, "baseline", true);
  // A query's 2^N corners lie on as many pages: with 4 KB pages nearly each costs a TLB miss.
  advise_huge_pages(file_.zone.data(), file_.zone.size() * sizeof(float));
  advise_huge_pages(file_.baseline.data(), file_.baseline.size() * sizeof(float));
}

std::vector<std::string> Zone::axis_names() const {
  std::vector<std::string> names;
  for (const Axis& a : axes()) names.push_back(a.name);
  return names;
}

std::span<const float> Zone::values(ZoneDataset dataset) const {
  if (dataset == ZoneDataset::Baseline && !has_baseline())
    throw std::invalid_argument("zone: the file holds no baseline");
  return dataset == ZoneDataset::Zone ? file_.zone : file_.baseline;
}

double Zone::value(std::span<const double> state, ZoneDataset dataset) const {
  return grid_.value(values(dataset), state);
}

int Zone::off_grid_axis(std::span<const double> state) const {
  return grid_.off_grid_axis(state);
}

double Zone::value_on_grid(std::span<const double> state, ZoneDataset dataset) const {
  return grid_.value_on_grid(values(dataset), state);
}

ZoneVerdict Zone::verdict(std::span<const double> state, double margin, ZoneDataset dataset) const {
  check_margin(margin, "zone query: margin");
  return verdict_of(value(state, dataset), margin);
}

std::vector<double> Zone::joint_state(const Pose& ego, const Pose& object,
                                      const Frame& reference) const {
  return std::visit(
      [&](const auto& m) {
        const auto z = m.joint_state(ego, object, reference);
        return std::vector<double>(z.begin(), z.end());
      },
      scenario().maneuver);
}

void Zone::value(std::span<const double> states, std::span<double> out, ZoneDataset dataset,
                 int threads) const {
  grid_.value(values(dataset), states, out, threads);
}

void Zone::verdict(std::span<const double> states, std::span<ZoneVerdict> out, double margin,
                   ZoneDataset dataset, int threads) const {
  check_margin(margin, "zone query: margin");
  std::vector<double> v(out.size());
  value(states, v, dataset, threads);
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = verdict_of(v[i], margin);
}

Slice2D Zone::slice(int ax, int ay, const std::vector<double>& at, ZoneDataset dataset) const {
  return grid_.slice(values(dataset), ax, ay, at);
}

}  // namespace hjzones
