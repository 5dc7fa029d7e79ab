#include "hjzones/zone_file.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "hjzones/maneuvers.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/value_file.hpp"
#include "hjzones/zones.hpp"

namespace hjzones {

std::string_view to_string(ZoneDataset d) {
  return d == ZoneDataset::Zone ? "zone" : "baseline";
}
ZoneDataset parse_zone_dataset(std::string_view text) {
  if (text == "zone") return ZoneDataset::Zone;
  if (text == "baseline") return ZoneDataset::Baseline;
  throw std::invalid_argument(
      fmt::format("dataset must be \"zone\" or \"baseline\", got \"{}\"", text));
}

namespace zone_file {

std::string program_version() {
  return "hjzones " HJZONES_VERSION;
}

std::map<std::string, std::string> scheme_attributes(const SchemeOptions& o) {
  return {{"scheme", std::string(to_string(o.scheme))},
          {"rk_order", std::to_string(o.rk_order)},
          {"cfl", fmt::format("{}", o.cfl)},
          {"dissipation", std::string(to_string(o.dissipation))},
          {"boundary", std::string(to_string(o.boundary))},
          {"bounded", o.bounded ? "yes" : "no"}};
}

std::map<std::string, std::string> identity(const Scenario& sc, const ZoneOptions& o) {
  return {{scenario_attribute, sc.text},
          {method_attribute, std::string(to_string(o.method))},
          {baseline_attribute, o.baseline ? "yes" : "no"},
          {sweep_collision_times_attribute, std::to_string(sc.sweep_collision_times)},
          {solver_attribute, fmt::format("{} RK{} CFL {}", to_string(sc.solver.scheme),
                                         sc.solver.rk_order, sc.solver.cfl)},
          {program_version_attribute, program_version()}};
}

}  // namespace zone_file

namespace {

// `header` as every zone file is written: the margin attributes set to the two margins, the
// stored scenario's [collision] margins to the same where they differ, no dataset list.
ValueFileContents zone_header(const std::string& path, ValueFileContents header,
                              const ValueMargin& value_margin,
                              const ValueMargin& baseline_value_margin) {
  using namespace zone_file;
  auto& a = header.attributes;
  a[value_margin_attribute] = fmt::format("{}", value_margin.uniform);
  a[baseline_value_margin_attribute] = fmt::format("{}", baseline_value_margin.uniform);
  // The growth attributes only where a part is local: a uniform file stays as it was.
  for (const auto& [name, value] :
       {std::pair{value_margin_per_clearance_attribute, value_margin.per_clearance},
        std::pair{baseline_value_margin_per_clearance_attribute,
                  baseline_value_margin.per_clearance}}) {
    if (value != 0)
      a[name] = fmt::format("{}", value);
    else
      a.erase(name);
  }
  if (const auto text = a.find(scenario_attribute); text != a.end()) {
    const std::string source = fmt::format("{} (attribute '{}')", path, scenario_attribute);
    const Scenario stored = parse_scenario(text->second, source);
    if (stored.zone_margin() != value_margin || stored.baseline_margin() != baseline_value_margin)
      text->second = with_value_margins(text->second, source, value_margin, baseline_value_margin);
  }
  header.datasets.clear();
  return header;
}

// The header and the datasets, as write_zone_file writes them; `block` and `comm` as
// write_value_file takes them.
void write_zone_datasets(const std::string& path, ValueFileContents header,
                         std::span<const float> zone, std::span<const float> baseline,
                         const ValueMargin& value_margin, const ValueMargin& baseline_value_margin,
                         const GridBlock& block, SlabComm* comm) {
  using namespace zone_file;
  std::vector<std::pair<std::string, std::span<const float>>> arrays = {{value_dataset, zone}};
  if (!baseline.empty()) arrays.emplace_back(baseline_dataset, baseline);
  write_value_file(path, zone_header(path, std::move(header), value_margin, baseline_value_margin),
                   arrays, block, comm);
}

}  // namespace

void write_zone_file(const std::string& path, ValueFileContents header, std::span<const float> zone,
                     std::span<const float> baseline, const ValueMargin& value_margin,
                     const ValueMargin& baseline_value_margin) {
  const GridBlock whole = GridBlock::whole(header.axes);
  write_zone_datasets(path, std::move(header), zone, baseline, value_margin, baseline_value_margin,
                      whole, nullptr);
}

void write_zone_file(const std::string& path, const Scenario& sc, const std::string& scenario_file,
                     const ZoneOptions& o, const ZoneValues& z) {
  using namespace zone_file;
  ValueFileContents h;
  h.axes = sc.axes;
  h.time = sc.horizon;
  h.attributes = scheme_attributes(sc.solver);
  h.attributes.insert({{scenario_attribute, sc.text},
                       {scenario_file_attribute, scenario_file},
                       {maneuver_attribute, std::string(maneuver_name(sc.maneuver))},
                       {method_attribute, std::string(to_string(o.method))},
                       {sweep_collision_times_attribute, std::to_string(sc.sweep_collision_times)},
                       {wall_seconds_attribute, fmt::format("{:.3f}", z.summary.wall_seconds)},
                       {program_version_attribute, program_version()}});
  write_zone_datasets(path, std::move(h), z.zone,
                      o.baseline ? std::span<const float>(z.baseline) : std::span<const float>(),
                      sc.zone_margin(), sc.baseline_margin(), z.block, o.comm);
}

void write_zone_file(const std::string& path, const ZoneFile& z) {
  write_zone_file(path, z.header, z.zone, z.baseline, z.value_margin, z.baseline_value_margin);
}

void write_quantised_zone_file(const std::string& path, ValueFileContents header,
                               const ValueMargin& value_margin,
                               const ValueMargin& baseline_value_margin,
                               const std::vector<QuantisedDataset>& datasets) {
  using namespace zone_file;
  const bool named = (datasets.size() == 1 || datasets.size() == 2) &&
                     datasets[0].name == value_dataset &&
                     (datasets.size() == 1 || datasets[1].name == baseline_dataset);
  if (!named)
    throw std::invalid_argument(fmt::format(
        "write_quantised_zone_file({}): the datasets must be '{}' and optionally '{}', in order",
        path, value_dataset, baseline_dataset));
  write_value_file(path, zone_header(path, std::move(header), value_margin, baseline_value_margin),
                   datasets);
}

namespace {

// The margin attribute `name`, `absent` where there is none; `fail` is called for one that is not
// a number in [0, largest].
template <class Fail>
double margin_of(const ValueFileContents& header, const char* name, double absent, double largest,
                 const char* unit, const Fail& fail) {
  const auto it = header.attributes.find(name);
  if (it == header.attributes.end()) {
    const auto& other = header.non_string_attributes;
    if (std::find(other.begin(), other.end(), name) != other.end())
      fail(fmt::format(
          "attribute '{}' is not a string; hjzones writes it as the text of a number in [0, {}] "
          "({})",
          name, largest, unit));
    return absent;
  }
  double m = 0;
  const char *first = it->second.data(), *last = first + it->second.size();
  const auto [end, ec] = std::from_chars(first, last, m);
  if (ec != std::errc() || end != last || !(m >= 0 && m <= largest))
    fail(fmt::format("attribute '{}' must be a number in [0, {}] ({}), got \"{}\"", name, largest,
                     unit, it->second));
  return m;
}

// {zone, baseline} margins; the baseline's is the zone's in a file written before it had its own.
template <class Fail>
std::pair<ValueMargin, ValueMargin> margins_of(const ValueFileContents& header, const Fail& fail) {
  using namespace zone_file;
  auto margin = [&](const char* uniform, const char* per_clearance, const ValueMargin& absent) {
    return ValueMargin{margin_of(header, uniform, absent.uniform, max_value_margin, "m", fail),
                       margin_of(header, per_clearance, absent.per_clearance,
                                 max_margin_per_clearance, "m per m", fail)};
  };
  const ValueMargin zone = margin(value_margin_attribute, value_margin_per_clearance_attribute, {});
  const bool own = header.attributes.contains(baseline_value_margin_attribute) ||
                   header.attributes.contains(baseline_value_margin_per_clearance_attribute);
  return {zone,
          margin(baseline_value_margin_attribute, baseline_value_margin_per_clearance_attribute,
                 own ? ValueMargin{zone.uniform, 0} : zone)};
}

}  // namespace

ZoneFile read_zone_file(const std::string& path) {
  using namespace zone_file;
  ZoneFile f;
  f.header = read_value_file_header(path);
  auto fail = [&](const std::string& why) {
    throw std::runtime_error(fmt::format("{}: not a zone file: {}", path, why));
  };
  auto attribute = [&](const char* name) {
    const auto it = f.header.attributes.find(name);
    if (it == f.header.attributes.end()) fail(fmt::format("attribute '{}' is missing", name));
    return it->second;
  };
  const auto& sets = f.header.datasets;
  if (std::find(sets.begin(), sets.end(), value_dataset) == sets.end())
    fail(fmt::format("dataset '{}' is missing", value_dataset));
  try {
    f.scenario = parse_scenario(attribute(scenario_attribute),
                                fmt::format("{} (attribute '{}')", path, scenario_attribute));
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  const std::string maneuver = attribute(maneuver_attribute);
  if (maneuver != maneuver_name(f.scenario.maneuver))
    fail(fmt::format("attribute '{}' is \"{}\" but the scenario's maneuver is \"{}\"",
                     maneuver_attribute, maneuver, maneuver_name(f.scenario.maneuver)));
  if (!same_nodes(f.header.axes, f.scenario.axes)) fail("its axes differ from its scenario's grid");
  std::tie(f.value_margin, f.baseline_value_margin) = margins_of(f.header, fail);
  f.zone = read_finite_dataset(path, value_dataset);
  if (std::find(sets.begin(), sets.end(), baseline_dataset) != sets.end())
    f.baseline = read_finite_dataset(path, baseline_dataset);
  return f;
}

ZoneFileVolume read_zone_volume(const std::string& path) {
  using namespace zone_file;
  const ValueFileContents h = read_value_file_header(path);
  ZoneFileVolume out;
  out.points = point_count(h.axes);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const auto m = h.attributes.find(maneuver_attribute);
  const std::optional<ManeuverSpec> maneuver =
      m == h.attributes.end() ? std::nullopt : make_maneuver(m->second);
  std::tie(out.value_margin, out.baseline_value_margin) = margins_of(
      h,
      [&](const std::string& why) { throw std::runtime_error(fmt::format("{}: {}", path, why)); });
  // A local margin's clearance needs the file's scenario (its maneuver and collision radius).
  std::optional<Scenario> scenario;
  auto raise = [&](std::span<float> v, const ValueMargin& margin) {
    if (margin.per_clearance == 0) {
      for (float& x : v) x = float(double(x) + margin.uniform);
      return;
    }
    if (!scenario) {
      const auto text = h.attributes.find(scenario_attribute);
      if (text == h.attributes.end())
        throw std::runtime_error(fmt::format(
            "{}: a local value margin ({}) but no attribute '{}' to measure the clearance with",
            path, margin.describe(), scenario_attribute));
      scenario = parse_scenario(text->second,
                                fmt::format("{} (attribute '{}')", path, scenario_attribute));
    }
    raise_by_margin(*scenario, v, margin);
  };
  // {grid, start slice} fractions, as stored and without the margin (V + m(z) <= 0)
  using Fractions = std::array<std::pair<double, double>, 2>;
  auto fractions = [&](const char* dataset, const ValueMargin& margin, std::int64_t& bad) {
    std::vector<float> v = read_value_dataset(path, dataset);
    bad = count_non_finite(std::span<const float>(v));
    if (bad) return Fractions{std::pair{nan, nan}, std::pair{nan, nan}};
    auto of = [&] {
      return std::pair{zone_fraction(v),
                       maneuver ? start_slice_fraction(h.axes, v, start_axes(*maneuver)) : nan};
    };
    const std::pair stored = of();
    if (margin == ValueMargin{}) return Fractions{stored, stored};
    raise(v, margin);
    return Fractions{stored, of()};
  };
  const Fractions zone = fractions(value_dataset, out.value_margin, out.zone_non_finite);
  std::tie(out.zone, out.zone_start) = zone[0];
  std::tie(out.zone_raw, out.zone_start_raw) = zone[1];
  out.has_baseline =
      std::find(h.datasets.begin(), h.datasets.end(), baseline_dataset) != h.datasets.end();
  const Fractions base = out.has_baseline ? fractions(baseline_dataset, out.baseline_value_margin,
                                                      out.baseline_non_finite)
                                          : Fractions{std::pair{nan, nan}, std::pair{nan, nan}};
  std::tie(out.baseline, out.baseline_start) = base[0];
  std::tie(out.baseline_raw, out.baseline_start_raw) = base[1];
  return out;
}

std::vector<float> read_finite_dataset(const std::string& path, const std::string& dataset) {
  std::vector<float> v = read_value_dataset(path, dataset);
  if (const std::int64_t bad = count_non_finite(std::span<const float>(v)))
    throw std::runtime_error(
        fmt::format("{}: dataset '{}' holds {} non-finite values of {}; the file is damaged or "
                    "from a failed solve",
                    path, dataset, bad, v.size()));
  return v;
}

}  // namespace hjzones
