// Batch zone queries between CSV files (zone.hpp).
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "hjzones/resources.hpp"
#include "hjzones/zone.hpp"
#include "io/text_file.hpp"

namespace hjzones {
namespace {

// The states of `path` in the zone's axis order, row-major.
std::vector<double> read_states(const std::string& path, const Zone& zone) {
  detail::TextLines in(path);
  std::string line;
  if (!in.next(line)) throw std::runtime_error(fmt::format("{}: empty file", path));
  const std::vector<std::string> head = detail::split_csv_line(line);
  std::vector<std::size_t> column;
  for (const Axis& a : zone.axes()) {
    std::size_t c = 0;
    while (c < head.size() && head[c] != a.name) ++c;
    if (c == head.size())
      throw std::runtime_error(fmt::format("{}:1: no column '{}' (the zone's axes: {})", path,
                                           a.name, fmt::join(zone.axis_names(), ", ")));
    column.push_back(c);
  }
  std::vector<double> states;
  while (in.next(line)) {
    const int row = in.row();
    // An input that never ends (a device) is refused before it outgrows the machine: the states
    // and their answers take about 2 x 8 bytes a coordinate.
    if (row % 65536 == 0)
      check_fits_in_memory(2.0 * sizeof(double) * double(states.size()),
                           fmt::format("{}: the query of {} states", path, row));
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = detail::split_csv_line(line);
    if (f.size() != head.size())
      throw std::runtime_error(
          fmt::format("{}:{}: {} columns, the header has {}", path, row, f.size(), head.size()));
    for (std::size_t c : column) states.push_back(detail::csv_number(path, row, head[c], f[c]));
  }
  return states;
}

}  // namespace

void QueryCsvOptions::validate() const {
  if (datasets.empty()) throw std::invalid_argument("QueryCsvOptions.datasets: no dataset");
  check_margin(margin, "QueryCsvOptions.margin");
  team_size(threads, "QueryCsvOptions");
}

std::int64_t query_csv(const Zone& zone, const std::string& states_path,
                       const std::string& out_path, const QueryCsvOptions& o) {
  o.validate();
  for (ZoneDataset d : o.datasets) (void)zone.values(d);  // a missing baseline throws now
  const std::vector<double> states = read_states(states_path, zone);
  const std::size_t d = std::size_t(zone.rank()), n = states.size() / d;
  std::vector<std::vector<double>> values(o.datasets.size(), std::vector<double>(n));
  for (std::size_t k = 0; k < o.datasets.size(); ++k)
    zone.value(states, values[k], o.datasets[k], o.threads);
  auto fill = [&](std::FILE* f) {
    std::string head = fmt::format("{}", fmt::join(zone.axis_names(), ","));
    for (ZoneDataset ds : o.datasets) {
      const std::string prefix = ds == ZoneDataset::Zone ? "" : std::string(to_string(ds)) + "_";
      head += fmt::format(",{0}value,{0}verdict", prefix);
    }
    fmt::print(f, "{}\n", head);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < d; ++k) fmt::print(f, "{}{}", k ? "," : "", states[i * d + k]);
      for (const std::vector<double>& v : values) {
        const std::string_view verdict = to_string(verdict_of(v[i], o.margin));
        if (std::isnan(v[i]))
          fmt::print(f, ",,{}", verdict);
        else
          fmt::print(f, ",{:.9g},{}", v[i], verdict);
      }
      fmt::print(f, "\n");
    }
  };
  if (out_path == "-")
    fill(stdout);
  else
    detail::write_text_atomically(out_path, fill);
  return std::int64_t(n);
}

}  // namespace hjzones
