// Zone files: value files (value_file.hpp; layout in docs/file-format.md) holding a zone's value
// V on the scenario's joint grid (zone = {V <= 0}), optionally its baseline, the scenario's text
// and the computation's settings. The dataset and attribute names live here only.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hjzones/scenario.hpp"
#include "hjzones/value_file.hpp"
#include "hjzones/value_margin.hpp"
#include "hjzones/zones.hpp"

namespace hjzones::zone_file {

// Datasets.
inline constexpr const char* value_dataset = "value";        // V of the maneuver zone
inline constexpr const char* baseline_dataset = "baseline";  // V without the maneuver
// Attributes besides the value file's own (strings).
inline constexpr const char* scenario_attribute = "scenario";  // the scenario file's text
inline constexpr const char* scenario_file_attribute = "scenario_file";
inline constexpr const char* maneuver_attribute = "maneuver";  // e.g. "lane_change"
inline constexpr const char* method_attribute = "method";      // "fused" or "sweep"
inline constexpr const char* baseline_attribute = "baseline";  // "yes" or "no"
inline constexpr const char* sweep_collision_times_attribute = "sweep_collision_times";
inline constexpr const char* solver_attribute = "solver";  // "eno2 RK2 CFL 0.75"
inline constexpr const char* wall_seconds_attribute = "wall_seconds";
inline constexpr const char* program_version_attribute = "program_version";
// The value margin m(z) = value_margin + value_margin_per_clearance * c(z) (value_margin.hpp;
// shortest round-trip decimals, metres and metres per metre) the zone's stored values are lowered
// by: `value` holds V - m(z) at each node (the scenario's [collision] margins, plus what
// calibration added; calibration.hpp), and `calibration` says how a calibrated margin was found.
// A file without an attribute has that part 0. The baseline_ pair is the baseline's (its own
// calibration, or the scenario's); a file without either has the baseline lowered by the zone's.
inline constexpr const char* value_margin_attribute = "value_margin";
inline constexpr const char* value_margin_per_clearance_attribute = "value_margin_per_clearance";
inline constexpr const char* baseline_value_margin_attribute = "baseline_value_margin";
inline constexpr const char* baseline_value_margin_per_clearance_attribute =
    "baseline_value_margin_per_clearance";
inline constexpr const char* calibration_attribute = "calibration";

// "hjzones 0.1.0".
std::string program_version();

// The scheme's settings as attributes (scheme, rk_order, cfl, dissipation), as every value file
// hjzones writes records them.
std::map<std::string, std::string> scheme_attributes(const SchemeOptions& solver);

// What identifies a zone computation: the scenario's text, the method, the baseline, the sweep's
// K, the scheme and the program. A checkpoint is resumed only by a computation of the same
// identity, and a zone file records it.
std::map<std::string, std::string> identity(const Scenario& scenario, const ZoneOptions& options);

}  // namespace hjzones::zone_file

namespace hjzones {

// The one writer of zone files: `header`'s axes, time and attributes, the margin attributes set
// to the two margins, and the stored scenario's [collision] margins set to the same where they
// differ (with_value_margins), so that a file's own scenario computes its zone; the datasets
// `zone` and, unless empty, `baseline` (the header's dataset list is not used); written
// atomically (write_value_file).
void write_zone_file(const std::string& path, ValueFileContents header, std::span<const float> zone,
                     std::span<const float> baseline, const ValueMargin& value_margin,
                     const ValueMargin& baseline_value_margin);
// Writes the zone (and the baseline, if computed) of `scenario` to `path`; `scenario_file` is the
// path it was read from. A distributed computation's ranks (options.comm) call it together, each
// with its block of the datasets (values.block), and write the file in turn (write_value_file).
void write_zone_file(const std::string& path, const Scenario& scenario,
                     const std::string& scenario_file, const ZoneOptions& options,
                     const ZoneValues& values);

// A zone file's two datasets: the maneuver zone (a collision counts only if the ego then
// completes its maneuver) and the baseline (any collision counts).
enum class ZoneDataset { Zone, Baseline };
std::string_view to_string(ZoneDataset d);
ZoneDataset parse_zone_dataset(std::string_view text);  // "zone" | "baseline"; throws

// A zone file read back: its header (axes, time, attributes, datasets), the scenario it was
// computed from (parsed from the stored text), and the zone's and the baseline's values (the
// baseline empty if the file has none), in the joint model's axis order.
struct ZoneFile {
  ValueFileContents header;
  Scenario scenario;
  std::vector<float> zone, baseline;
  ValueMargin value_margin;           // the zone dataset holds V - m(z) (value_margin_attribute)
  ValueMargin baseline_value_margin;  // the baseline's (baseline_value_margin_attribute)
  const ValueMargin& margin(ZoneDataset d) const {
    return d == ZoneDataset::Zone ? value_margin : baseline_value_margin;
  }
};
// Throws std::runtime_error naming the file and what is wrong: not a value file, no `value`
// dataset, a missing or unparsable scenario, a `maneuver` attribute or axes that disagree with
// the scenario, a non-finite value.
ZoneFile read_zone_file(const std::string& path);
// Writes `z` (its header, values and margins) with the one writer above.
void write_zone_file(const std::string& path, const ZoneFile& z);
// The same file with its datasets in codes (value_file.hpp, QuantisedDataset; the compact export,
// quantise.hpp): `datasets` the zone's and, if the file has one, the baseline's, named
// zone_file::value_dataset and baseline_dataset in that order (std::invalid_argument otherwise);
// the header and margins as write_zone_file writes them.
void write_quantised_zone_file(const std::string& path, ValueFileContents header,
                               const ValueMargin& value_margin,
                               const ValueMargin& baseline_value_margin,
                               const std::vector<QuantisedDataset>& datasets);

// The volumes a zone file holds: fractions of the grid's nodes with V <= 0, NaN where a dataset
// holds non-finite values (such a node is neither inside nor outside; the file is damaged or
// from a failed solve).
struct ZoneFileVolume {
  double zone = 0, baseline = 0;  // baseline: NaN if there is none
  // The same on the maneuver's start slice (start_axes at 0; zones.hpp, start_slice_fraction);
  // NaN without a known maneuver attribute, or where a dataset holds non-finite values.
  double zone_start = 0, baseline_start = 0;
  // The same four without the file's value margins (V + m(z) <= 0): the sets the solves gave,
  // before the margins that a calibration or the [collision] margins took away.
  double zone_raw = 0, baseline_raw = 0, zone_start_raw = 0, baseline_start_raw = 0;
  ValueMargin value_margin, baseline_value_margin;
  bool has_baseline = false;
  std::int64_t zone_non_finite = 0, baseline_non_finite = 0;
  std::int64_t points = 0;
};
ZoneFileVolume read_zone_volume(const std::string& path);

// Reads one dataset of a value file, refusing (std::runtime_error naming the file and dataset) one
// that holds a non-finite value.
std::vector<float> read_finite_dataset(const std::string& path, const std::string& dataset);

}  // namespace hjzones
