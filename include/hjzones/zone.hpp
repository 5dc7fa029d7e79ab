// A zone opened for queries: "is this object safety-critical for the maneuver the ego is doing?"
// asked for every object of every frame. A query is a grid look-up with multilinear
// interpolation of the stored value V (zone = {V <= 0}) at joint coordinates z (one per axis, in
// the axes' order and units, zone_file.hpp): GridInterpolator (grid_interpolator.hpp) gives the
// formula. A periodic axis (a heading) wraps; on a non-periodic axis a coordinate outside [lower,
// upper] is outside the modelled box: the value is NaN and the verdict OffGrid, never clamped to
// an answer. That holds for the speed axes too, whose bounds are the vehicles' model limits: the
// zone says nothing of a vehicle faster than its model allows (a caller that knows better may
// clamp the speed itself).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hjzones/geometry.hpp"
#include "hjzones/grid.hpp"
#include "hjzones/grid_interpolator.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/zone_file.hpp"

namespace hjzones {

enum class ZoneVerdict : std::uint8_t {
  Inside,   // V <= margin
  Outside,  // V > margin
  OffGrid,  // a coordinate outside the modelled box or the periodic wraps, or not finite
};
std::string_view to_string(ZoneVerdict v);  // "inside", "outside", "off_grid"
// The verdict of a queried value: OffGrid for NaN (Zone::value's answer off the grid).
ZoneVerdict verdict_of(double value, double margin);
// A margin (m) must be a finite number: NaN would make every state outside, -inf every state
// outside and +inf every one inside. Throws std::invalid_argument "WHAT = M must be a finite
// number (m)". Every query entry point taking a margin checks it here.
void check_margin(double margin, std::string_view what);

class Zone {
 public:
  // Reads and validates a zone file (read_zone_file: std::runtime_error naming the file and what
  // is wrong, for a truncated or corrupt file, a missing or contradicting attribute, a shape
  // unlike the scenario's grid, a non-finite value).
  explicit Zone(const std::string& path);
  // A zone file already in memory, validated alike (std::invalid_argument).
  explicit Zone(ZoneFile file);

  const std::vector<Axis>& axes() const { return file_.scenario.axes; }
  int rank() const { return int(axes().size()); }
  std::vector<std::string> axis_names() const;  // in the axes' order
  const Scenario& scenario() const { return file_.scenario; }
  // The file it was opened from: header, scenario, margins and values.
  const ZoneFile& file() const { return file_; }
  bool has_baseline() const { return !file_.baseline.empty(); }
  // The margins already in the values (value_margin.hpp): a state is inside if V <= 0.
  const ValueMargin& value_margin() const { return file_.value_margin; }
  const ValueMargin& baseline_value_margin() const { return file_.baseline_value_margin; }
  // The grid's values, row-major (zone_file.hpp); throws std::invalid_argument for a baseline
  // the file does not hold.
  std::span<const float> values(ZoneDataset dataset = ZoneDataset::Zone) const;

  // V at one state (rank() coordinates), NaN off the grid. Throws std::invalid_argument for a
  // state of another size or a missing baseline.
  double value(std::span<const double> state, ZoneDataset dataset = ZoneDataset::Zone) const;
  ZoneVerdict verdict(std::span<const double> state, double margin = 0,
                      ZoneDataset dataset = ZoneDataset::Zone) const;
  // Why a state is off the grid: the first axis whose coordinate is outside the modelled box
  // (or not finite), -1 if the state is on the grid (value's own test).
  int off_grid_axis(std::span<const double> state) const;
  // V at a state that must lie on the grid: std::out_of_range naming the first axis off it.
  double value_on_grid(std::span<const double> state,
                       ZoneDataset dataset = ZoneDataset::Zone) const;

  // The 2D slice through the nodes of axes `ax` and `ay`, the other axes at `at[k]` (rank()
  // coordinates; at[ax] and at[ay] ignored), each value as value() gives it; std::out_of_range
  // naming a fixed axis off the grid.
  Slice2D slice(int ax, int ay, const std::vector<double>& at,
                ZoneDataset dataset = ZoneDataset::Zone) const;

  // The joint coordinates of an object seen from the ego, both given by world poses, with the
  // maneuver's reference in the world (the lane frame, the turn's rail start; geometry.hpp): the
  // maneuver's own joint_state, in the zone's axis order.
  std::vector<double> joint_state(const Pose& ego, const Pose& object,
                                  const Frame& reference) const;

  // Batches: `states` row-major, n x rank(); out has n entries. `threads` 0: all cores; the
  // results do not depend on it. From 4,096 states on they are answered in the order of their
  // cells (faster over a large grid; each answer equals the single query's).
  void value(std::span<const double> states, std::span<double> out,
             ZoneDataset dataset = ZoneDataset::Zone, int threads = 0) const;
  void verdict(std::span<const double> states, std::span<ZoneVerdict> out, double margin = 0,
               ZoneDataset dataset = ZoneDataset::Zone, int threads = 0) const;

 private:
  ZoneFile file_;
  GridInterpolator grid_;
};

// Batch queries between CSV files: `states_path` has a header naming at least the zone's axes
// (in any order; other columns are ignored) and one state per row; `out_path` ("-": standard
// output; otherwise written to OUT.tmp and renamed) gets the axis columns in the zone's order,
// then per dataset its value and verdict (`value`, `verdict`, `baseline_value`, ...; the value
// empty off the grid). Throws std::runtime_error naming the file, row and column of a bad field
// or a missing axis column, before anything is written. Returns the number of rows.
struct QueryCsvOptions {
  std::vector<ZoneDataset> datasets = {ZoneDataset::Zone};  // at least one
  double margin = 0;                                        // m, finite: inside if V <= margin
  int threads = 0;                                          // 0..max_threads, 0: all cores
  // Throws std::invalid_argument naming the field of a value out of its range.
  void validate() const;
};
std::int64_t query_csv(const Zone& zone, const std::string& states_path,
                       const std::string& out_path, const QueryCsvOptions& options = {});

}  // namespace hjzones
