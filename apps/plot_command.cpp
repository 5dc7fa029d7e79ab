#include "plot_command.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/arguments.hpp"
#include "hjzones/grid_interpolator.hpp"
#include "hjzones/output_file.hpp"
#include "hjzones/plot.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/value_file.hpp"
#include "hjzones/zone_file.hpp"

namespace hjzones::cli {
namespace {

int axis_index(const std::vector<Axis>& axes, const std::string& name, const std::string& file) {
  for (std::size_t k = 0; k < axes.size(); ++k)
    if (axes[k].name == name) return int(k);
  std::string names;
  for (const Axis& a : axes) names += (names.empty() ? "" : ", ") + a.name;
  throw std::invalid_argument(fmt::format("{}: no axis named '{}' (axes: {})", file, name, names));
}

}  // namespace

int run_plot(const PlotRequest& req) {
  const ValueFileContents h = read_value_file_header(req.file);
  if (req.axes.size() != 2)
    throw std::invalid_argument(
        fmt::format("--axes: give two axis names, got {}", req.axes.size()));
  const int ax = axis_index(h.axes, req.axes[0], req.file);
  const int ay = axis_index(h.axes, req.axes[1], req.file);
  if (ax == ay) throw std::invalid_argument("--axes: the two axes must differ");

  const std::vector<double> at = parse_slice_position(h.axes, ax, ay, req.at, "--at");
  std::string where;
  for (std::size_t k = 0; k < h.axes.size(); ++k)
    if (int(k) != ax && int(k) != ay)
      where += fmt::format("{}{} = {:g}", where.empty() ? "" : ", ", h.axes[k].name, at[k]);

  check_output_file(req.out, "--out", {req.file});

  // A NaN node is neither inside nor outside: such a file is refused, not drawn as "safe".
  auto dataset = [&](const char* name) { return read_finite_dataset(req.file, name); };
  const GridInterpolator grid(h.axes, req.file);
  SlicePlot plot;
  plot.zone = grid.slice(dataset(zone_file::value_dataset), ax, ay, at);
  const bool has_baseline = std::find(h.datasets.begin(), h.datasets.end(),
                                      zone_file::baseline_dataset) != h.datasets.end();
  if (has_baseline) plot.baseline = grid.slice(dataset(zone_file::baseline_dataset), ax, ay, at);
  plot.title = where.empty() ? req.file : fmt::format("{} at {}", req.file, where);
  write_slice_plot(req.out, plot);
  fmt::print("wrote {} ({} x {} slice{})\n", req.out, h.axes[ax].name, h.axes[ay].name,
             has_baseline ? ", with baseline" : "");
  return 0;
}

}  // namespace hjzones::cli

namespace hjzones::cli {

Command add_plot_command(CLI::App& app) {
  auto req = std::make_shared<PlotRequest>();
  CLI::App* plot = app.add_subcommand("plot", "draw a 2D slice of a value or zone file (PNG/SVG)");
  plot->add_option("FILE", req->file, "value file (HDF5)")->required();
  plot->add_option("--axes", req->axes, "the two axes to draw: NAME,NAME")
      ->delimiter(',')
      ->required();
  plot->add_option("--at", req->at, "the other axes' values: NAME=VALUE,...")->delimiter(',');
  plot->add_option("--out", req->out, "picture to write (.png or .svg)")->required();
  return {plot, [req] { return run_plot(*req); }};
}

}  // namespace hjzones::cli
