// Compact zone files for deployment: the values stored as 8- or 16-bit codes
// (value_file.hpp, QuantisedDataset), every node's value rounded towards the inside:
//   decoded(code) <= V  at every node,
// so that a node in the float zone (V <= m) is in the quantised one for any margin m, and so is
// every state between nodes: a multilinear interpolation weighs the corners with weights >= 0,
// so the interpolated decoded value is <= the interpolated V.
//
// Codes are evenly spaced in u = asinh(V / scale) from the smallest value to the largest:
//   step = (asinh(max V / scale) - offset) / (2^bits - 1),  offset <= asinh(min V / scale),
//   code = the largest c with  scale sinh(offset + c step) <= V - slack(V),
// with slack(V) = 1e-6 |V| + 1e-7 m, which covers float32 rounding and a reader's sinh differing
// in its last bits. Near V = 0 codes are about scale * step apart (metres), far from it relatively
// step apart: the values that decide verdicts (|V| of a few metres) keep the finest resolution,
// and the deep interior (a lane change's V reaches -40 km) still fits.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hjzones/value_file.hpp"

namespace hjzones {

struct QuantiseOptions {
  int bits = 16;       // 8 or 16
  double scale = 1.0;  // m, in [1e-6, 1e6]: below it the codes are nearly evenly spaced in metres
  // export_quantised_zone fails when the compact zone holds more nodes than the float one by more
  // than this share of the float zone's: the codes of a scale far from the values' (a scale of
  // 1 km spaces 8-bit codes 160 m apart on a lane change) would grow the zone without a word. The
  // shipped zones grow by at most 0.12 % at 8 bits (docs/queries.md).
  double max_growth = 0.01;  // in [0, 1e6]
  // Throws std::invalid_argument naming the field.
  void validate() const;
};

// The codes of `values` (the name given to the dataset).
QuantisedDataset quantise_towards_inside(const std::string& name, std::span<const float> values,
                                         const QuantiseOptions& options);

// Per dataset: how far the decoded values lie below the float ones, and the checks that no value
// was raised and that the zone holds every node it held (raised and inside_lost are 0).
struct QuantisedDatasetReport {
  std::string name;
  double worst_below = 0;       // m: max over all nodes of V - decoded
  double worst_below_near = 0;  // m: the same over nodes with |V| <= 1 m, where verdicts flip
  std::int64_t inside_float = 0, inside_quantised = 0;  // nodes with V <= 0, decoded <= 0
  std::int64_t inside_lost = 0;                         // nodes with V <= 0 and decoded > 0
  std::int64_t raised = 0;                              // nodes with decoded > V
};
struct QuantiseSummary {
  std::string in, out;
  int bits = 16;
  std::uintmax_t in_bytes = 0, out_bytes = 0;  // the files' sizes
  std::vector<QuantisedDatasetReport> datasets;
  std::string report() const;  // a few lines for people
};

// Writes `in`'s zone file with its datasets quantised to `out` (attributes kept, plus
// "quantised"): to OUT.tmp first, read back as a user would and compared with `in` node by node,
// renamed onto `out` only if no inside node was lost, no value raised and the zone grew by at
// most max_growth; else std::runtime_error saying which, OUT.tmp removed and `out` untouched.
QuantiseSummary export_quantised_zone(const std::string& in, const std::string& out,
                                      const QuantiseOptions& options);

}  // namespace hjzones
