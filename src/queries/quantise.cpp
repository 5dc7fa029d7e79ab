#include "hjzones/quantise.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/output_file.hpp"
#include "hjzones/zone_file.hpp"

namespace hjzones {
namespace {

double slack(double v) {
  return 1e-6 * std::abs(v) + 1e-7;
}

}  // namespace

void QuantiseOptions::validate() const {
  if (bits != 8 && bits != 16)
    throw std::invalid_argument(fmt::format("quantise: bits = {} must be 8 or 16", bits));
  if (!(scale >= 1e-6 && scale <= 1e6))
    throw std::invalid_argument(
        fmt::format("quantise: scale = {} must be in [1e-6, 1e6] m", scale));
  if (!(max_growth >= 0 && max_growth <= 1e6))
    throw std::invalid_argument(
        fmt::format("quantise: max_growth = {} must be in [0, 1e6]", max_growth));
}

QuantisedDataset quantise_towards_inside(const std::string& name, std::span<const float> values,
                                         const QuantiseOptions& options) {
  options.validate();
  if (values.empty()) throw std::invalid_argument("quantise: no values");
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const double lo = *lo_it, hi = *hi_it, s = options.scale;
  const int top = (1 << options.bits) - 1;
  QuantisedDataset q{name, options.bits, std::asinh((lo - slack(lo)) / s), 1.0, s, {}};
  // Code 0 must decode at or below the smallest value, whatever sinh's last bits.
  while (decode_quantised_exact(q.offset, 0, s, 0) > lo - slack(lo))
    q.offset -= 1e-12 * (1 + std::abs(q.offset));
  q.step = std::max((std::asinh(hi / s) - q.offset) / top, 1e-12);
  q.codes.resize(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    int c = int(std::clamp(std::floor((std::asinh(v / s) - q.offset) / q.step), 0.0, double(top)));
    while (c > 0 && decode_quantised_exact(q.offset, q.step, s, std::uint16_t(c)) > v - slack(v))
      --c;
    q.codes[i] = std::uint16_t(c);
  }
  return q;
}

std::string QuantiseSummary::report() const {
  std::string s = fmt::format("{} -> {}: {} bits, {:.1f} MB -> {:.1f} MB ({:.1f} %)\n", in, out,
                              bits, double(in_bytes) / 1e6, double(out_bytes) / 1e6,
                              in_bytes ? 100.0 * double(out_bytes) / double(in_bytes) : 0.0);
  for (const QuantisedDatasetReport& d : datasets)
    s += fmt::format(
        "  {}: decoded values at most {:.3g} m below the float ones ({:.3g} m where |V| <= 1 m); "
        "inside {} -> {} nodes, {} lost, {} values raised\n",
        d.name, d.worst_below, d.worst_below_near, d.inside_float, d.inside_quantised,
        d.inside_lost, d.raised);
  return s;
}

QuantiseSummary export_quantised_zone(const std::string& in, const std::string& out,
                                      const QuantiseOptions& options) {
  options.validate();
  check_output_file(out, "--out", {in});
  const ZoneFile zone = read_zone_file(in);
  std::vector<QuantisedDataset> datasets;
  std::vector<const std::vector<float>*> originals;
  for (const auto& [name, values] : {std::pair{zone_file::value_dataset, &zone.zone},
                                     std::pair{zone_file::baseline_dataset, &zone.baseline}}) {
    if (values->empty()) continue;
    datasets.push_back(quantise_towards_inside(name, *values, options));
    originals.push_back(values);
  }
  ValueFileContents header = zone.header;
  header.attributes["quantised"] =
      fmt::format("{} bits, asinh(V / {} m), rounded towards the inside, from {}", options.bits,
                  options.scale, in);
  // Staged: `out` is replaced only by a file that passed the comparison below.
  const std::string staged = out + ".tmp";
  write_quantised_zone_file(staged, header, zone.value_margin, zone.baseline_value_margin,
                            datasets);
  QuantiseSummary s{
      in, out, options.bits, std::filesystem::file_size(in), std::filesystem::file_size(staged),
      {}};
  std::string failure;
  try {
    const ZoneFile back = read_zone_file(staged);
    for (std::size_t k = 0; k < datasets.size(); ++k) {
      const std::vector<float>& v = *originals[k];
      const std::vector<float>& d = k == 0 ? back.zone : back.baseline;
      QuantisedDatasetReport r{datasets[k].name};
      for (std::size_t i = 0; i < v.size(); ++i) {
        const double below = double(v[i]) - double(d[i]);
        r.worst_below = std::max(r.worst_below, below);
        if (std::abs(v[i]) <= 1) r.worst_below_near = std::max(r.worst_below_near, below);
        r.inside_float += v[i] <= 0;
        r.inside_quantised += d[i] <= 0;
        r.inside_lost += v[i] <= 0 && d[i] > 0;
        r.raised += d[i] > v[i];
      }
      const double growth = double(r.inside_quantised - r.inside_float) /
                            double(std::max<std::int64_t>(1, r.inside_float));
      std::string why;
      if (r.inside_lost || r.raised)
        why = fmt::format("the {}-bit '{}' lost {} inside nodes and raised {} values", options.bits,
                          r.name, r.inside_lost, r.raised);
      else if (growth > options.max_growth)
        why = fmt::format(
            "the {}-bit codes of scale {} m grow the '{}' zone from {} to {} nodes (+{:.3g} %, "
            "more than max_growth {:.3g} %); choose a scale near the values near the boundary "
            "(default 1 m) or 16 bits",
            options.bits, options.scale, r.name, r.inside_float, r.inside_quantised, 100 * growth,
            100 * options.max_growth);
      if (failure.empty()) failure = why;
      s.datasets.push_back(r);
    }
  } catch (const std::exception& e) {
    failure = fmt::format("the compact file failed its own reading: {}", e.what());
  }
  if (!failure.empty()) {
    std::filesystem::remove(staged);
    throw std::runtime_error(fmt::format("export: {}; {} not written", failure, out));
  }
  std::filesystem::rename(staged, out);
  return s;
}

}  // namespace hjzones
