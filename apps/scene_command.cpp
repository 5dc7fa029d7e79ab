#include "scene_command.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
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
  const FramesFile frames = write_simulated_frames(req.scenario, req.ego, req.detector, req.out);
  fmt::print("wrote {}: {} frames, {} ground-truth objects, {} detections\n", req.out,
             frames.frames.size(), frames.objects(), frames.detections());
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

namespace hjzones::cli {

Command add_scene_command(CLI::App& app) {
  auto sc = std::make_shared<SceneRequest>();
  CLI::App* scene = app.add_subcommand(
      "scene", "the zone's verdict on every object at every step of a CommonRoad scenario");
  scene->add_option("ZONE", sc->zone, "zone file (HDF5)")->required();
  scene->add_option("SCENARIO", sc->scenario, "CommonRoad scenario (XML, 2020a)")->required();
  scene->add_option("--out", sc->out, "CSV table to write (default -: standard output)");
  scene
      ->add_option("--ego", sc->ego,
                   "the ego's obstacle id (default: the planning problem's vehicle)")
      ->check(integer_check("--ego", 1, std::numeric_limits<long>::max()));
  scene->add_option("--margin", sc->margin, "inside if V <= margin, m (default 0)")
      ->check(finite_check("--margin"));
  scene->add_option("--draw", sc->draw, "steps to draw, comma separated")->delimiter(',');
  scene->add_option("--draw-dir", sc->draw_dir, "folder for the pictures (default .)");
  scene->add_option("--format", sc->format, "png (default) | svg");
  scene->add_option("--view", sc->view,
                    "pictures: half-width of the view around the ego, m (default: the zone's box)");
  scene->add_option("--threads", sc->threads, "threads (0: all)")->check(threads_check());
  return {scene, [sc] { return run_scene(*sc); }};
}

Command add_frames_command(CLI::App& app) {
  auto fr = std::make_shared<FramesRequest>();
  CLI::App* frames = app.add_subcommand(
      "frames", "perception frames (JSON Lines) from a CommonRoad scenario, simulated detector");
  frames->add_option("--from", fr->scenario, "CommonRoad scenario (XML, 2020a)")->required();
  frames->add_option("--out", fr->out, "frames file to write (JSON Lines)")->required();
  frames->add_option("--ego", fr->ego, "the ego's obstacle id (default: the planning problem's)")
      ->check(integer_check("--ego", 1, std::numeric_limits<long>::max()));
  DetectorOptions& d = fr->detector;
  frames->add_option("--miss-rate", d.miss_rate,
                     "miss probability at distance 0 (default 0.05), rising to 1 at --range");
  frames->add_option("--range", d.range, "detection range, m (default 100)");
  frames->add_option("--detector-noise", d.position_noise,
                     "position noise (standard deviation), m (default 0.3)");
  frames->add_option("--heading-noise", d.heading_noise, "heading noise, rad (default 0.05)");
  frames->add_option("--speed-noise", d.speed_noise, "speed noise, m/s (default 0.3)");
  frames->add_option("--false-alarms", d.false_alarms, "mean false alarms per frame (default 0.5)");
  frames->add_option("--seed", d.seed, "random seed (default 1)");
  return {frames, [fr] { return run_frames(*fr); }};
}

Command add_filter_command(CLI::App& app) {
  auto fi = std::make_shared<FilterRequest>();
  CLI::App* filter = app.add_subcommand(
      "filter",
      "detection recall and precision over all objects, the zone's, the baseline's "
      "and a radius");
  filter->add_option("ZONE", fi->zone, "zone file (HDF5)")->required();
  filter->add_option("FRAMES", fi->frames, "frames file (JSON Lines, hjzones frames)")->required();
  FilterOptions& o = fi->options;
  filter
      ->add_option("--match-radius", o.match_radius,
                   "a detection matches an object within this, m (default 2)")
      ->check(number_check("--match-radius", 0, true));
  filter->add_option("--radius", o.radius, "the plain distance subset, m (default 50)")
      ->check(number_check("--radius", 0, true));
  filter->add_option("--margin", o.margin, "inside if V <= margin, m (default 0)")
      ->check(finite_check("--margin"));
  filter->add_option("--threads", o.threads, "threads (0: all)")->check(threads_check());
  return {filter, [fi] { return run_filter(*fi); }};
}

}  // namespace hjzones::cli
