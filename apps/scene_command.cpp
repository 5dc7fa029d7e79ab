#include "scene_command.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/commonroad.hpp"
#include "hjzones/maneuvers.hpp"
#include "hjzones/output_file.hpp"
#include "hjzones/perception.hpp"
#include "hjzones/scene.hpp"
#include "hjzones/zone.hpp"

namespace hjzones::cli {

int run_scene(const SceneRequest& req) {
  check_scene_view(req.view, "--view");
  if (req.format != "png" && req.format != "svg")
    throw std::invalid_argument(fmt::format("--format: '{}' must be png or svg", req.format));
  if (req.out != "-") check_output_file(req.out, "--out", {req.zone, req.scenario});
  const Zone zone(req.zone);
  const Scene scene = read_commonroad(req.scenario);
  const SceneEgo ego = scene_ego(scene, req.ego);
  const int last = ego.first_step + int(ego.poses.size()) - 1;
  for (int step : req.draw)
    if (step < ego.first_step || step > last)
      throw std::invalid_argument(
          fmt::format("--draw: step {} is not one the ego is on record at "
                      "({} to {})",
                      step, ego.first_step, last));
  std::vector<std::pair<std::string, std::string>> outputs{
      {"--out", req.out == "-" ? "" : req.out}};
  for (int step : req.draw)
    outputs.emplace_back(
        "a picture of --draw",
        (std::filesystem::path(req.draw_dir) /
         fmt::format("{}_step{}.{}", std::filesystem::path(req.scenario).stem().string(), step,
                     req.format))
            .string());
  check_distinct_outputs(outputs);
  if (!req.draw.empty()) std::filesystem::create_directories(req.draw_dir);

  const std::vector<SceneRow> rows =
      evaluate_scene(zone, scene, ego, {req.ego, req.margin, req.threads});
  write_scene_csv(req.out, zone, scene, rows);
  std::FILE* report = req.out == "-" ? stderr : stdout;
  const SceneCounts c = count_classes(rows, zone.rank());
  auto share = [&](std::int64_t n) { return c.rows ? 100.0 * double(n) / double(c.rows) : 0.0; };
  fmt::print(report, "{}: {}, ego: {}\n", req.scenario, scene.benchmark_id, ego.description);
  fmt::print(report,
             "{} objects x {} steps = {} rows: zone {} ({:.1f} %), baseline only {} ({:.1f} %), "
             "neither {} ({:.1f} %), off the grid {} ({:.1f} %)\n",
             c.objects, c.steps, c.rows, c.zone, share(c.zone), c.baseline_only,
             share(c.baseline_only), c.neither, share(c.neither), c.off_grid, share(c.off_grid));
  if (c.off_grid) {
    std::string why;
    for (std::size_t k = 0; k < c.off_grid_by_axis.size(); ++k)
      if (c.off_grid_by_axis[k])
        why += fmt::format("{}{} {}", why.empty() ? "" : ", ", zone.axis_names()[k],
                           c.off_grid_by_axis[k]);
    fmt::print(report, "off the grid along (the first axis outside the box): {}\n", why);
  }
  for (std::size_t k = 0; k < req.draw.size(); ++k) {
    const int step = req.draw[k];
    const std::string& path = outputs[k + 1].second;
    draw_scene_step(path, zone, scene, ego, rows, step, req.view);
    fmt::print(report, "drew {}\n", path);
  }
  if (req.out != "-") fmt::print("wrote {} ({} rows)\n", req.out, rows.size());
  return 0;
}

int run_frames(const FramesRequest& req) {
  req.detector.validate();
  check_output_file(req.out, "--out", {req.scenario});
  const Scene scene = read_commonroad(req.scenario);
  const FramesFile frames = simulate_frames(scene, scene_ego(scene, req.ego), req.detector);
  write_frames(req.out, frames);
  std::size_t objects = 0, detections = 0;
  for (const PerceptionFrame& f : frames.frames)
    objects += f.objects.size(), detections += f.detections.size();
  fmt::print("wrote {}: {} frames, {} ground-truth objects, {} detections\n", req.out,
             frames.frames.size(), objects, detections);
  fmt::print("ground truth: {}\ndetections: {}\n", frames.source, frames.detector);
  return 0;
}

int run_filter(const FilterRequest& req) {
  req.options.validate();  // before the files are read
  const Zone zone(req.zone);
  const FramesFile frames = read_frames(req.frames);
  const PerceptionMetrics m = evaluate_perception(zone, frames, req.options);
  fmt::print("{}: {} frames\nground truth: {}\ndetections: {}\n", req.frames, m.frames,
             frames.source, frames.detector);
  fmt::print("{:<28} {:>8} {:>8} {:>13} {:>8} {:>10}\n", "objects", "count", "matched",
             "false alarms", "recall", "precision");
  auto percent = [](double v) {
    return std::isnan(v) ? std::string("-") : fmt::format("{:.1f} %", 100 * v);
  };
  auto line = [&](const std::string& name, const DetectionCounts& c) {
    fmt::print("{:<28} {:>8} {:>8} {:>13} {:>8} {:>10}\n", name, c.objects, c.matched,
               c.false_alarms, percent(c.recall()), percent(c.precision()));
  };
  line("all", m.all);
  line(fmt::format("in the {} zone", maneuver_title(zone.scenario().maneuver)), m.zone);
  if (zone.has_baseline()) line("in the baseline zone", m.baseline);
  line(fmt::format("within {:g} m", req.options.radius), m.radius);
  fmt::print(
      "(a detection matches an object within {:g} m, one to one, nearest first; a false "
      "alarm counts in a subset if its own pose is in it; {} ground-truth objects lie off "
      "the zone's grid and are in no zone subset)\n",
      req.options.match_radius, m.off_grid);
  return 0;
}

}  // namespace hjzones::cli
