// Perception metrics restricted to a zone: frames of ground-truth objects and detections, a
// simulated detector that makes such frames from a recorded scene, and detection recall and
// precision over all objects, over the zone's, over the baseline zone's and within a plain
// distance radius of the ego.
//
// A detection matches a ground-truth object of its frame if their centres are within the match
// radius; pairs are taken one to one, nearest first. For a subset S of the ground truth (the
// zone's objects, ...):
//   recall(S)    = matched objects of S / objects of S,
//   precision(S) = matched objects of S / (matched objects of S + false alarms in S),
// where a false alarm (a detection matching nothing) is in S if its own pose is: the zone judges
// the detection as it judges an object.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hjzones/commonroad.hpp"
#include "hjzones/geometry.hpp"
#include "hjzones/scene.hpp"
#include "hjzones/zone.hpp"

namespace hjzones {

struct PerceivedObject {
  long id = 0;  // ground truth: the object's id; detections: their index in the frame
  Pose pose{};
};

// One frame: the ego, its lane frame (where the scene has a road), the ground truth and the
// detections.
struct PerceptionFrame {
  int step = 0;
  double time = 0;  // s
  Pose ego{};
  std::optional<Frame> lane;
  std::vector<PerceivedObject> objects, detections;
};

// The frames file: JSON Lines, a header line and one frame per line (docs/queries.md):
//   {"format": "hjzones-frames", "version": 1, "source": "...", "detector": "..."}
//   {"step": 0, "time": 0.0, "ego": {"x":..,"y":..,"heading":..,"speed":..},
//    "lane": {"x":..,"y":..,"heading":..}, "objects": [{"id": 7, "x":..,...}, ...],
//    "detections": [{"x":..,...}, ...]}
// "lane" may be left out where there is no road (then only a zone whose maneuver starts at the
// ego's pose can judge the frame).
struct FramesFile {
  std::string source;    // where the ground truth comes from
  std::string detector;  // what made the detections (e.g. "simulated: ...")
  std::vector<PerceptionFrame> frames;

  std::size_t objects() const;     // ground-truth objects over all frames
  std::size_t detections() const;  // detections over all frames
};
// Writes the file (OUT.tmp renamed). Reading throws std::runtime_error naming the file, the line
// and the field of anything missing, mistyped or not finite.
void write_frames(const std::string& path, const FramesFile& file);
FramesFile read_frames(const std::string& path);

// The simulated detector: per object and frame, missed with probability
//   miss_rate + (1 - miss_rate) min(d / range, 1)   (d: distance to the ego),
// else detected with Gaussian noise on position, heading and speed; per frame a Poisson number
// of false alarms, uniform over the disc of radius `range` around the ego, any heading, speeds
// uniform in [0, false_alarm_speed]. Seeded: the same seed and build give the same frames.
struct DetectorOptions {
  double miss_rate = 0.05;        // at distance 0, in [0, 1]
  double range = 100;             // m, > 0: nothing is detected beyond it
  double position_noise = 0.3;    // m, standard deviation per coordinate, >= 0
  double heading_noise = 0.05;    // rad, >= 0
  double speed_noise = 0.3;       // m/s, >= 0
  double false_alarms = 0.5;      // mean per frame, >= 0
  double false_alarm_speed = 15;  // m/s, >= 0
  std::uint64_t seed = 1;
  // Throws std::invalid_argument naming the field of a value out of its range.
  void validate() const;
  std::string describe() const;  // one line, for the frames file's header
};
FramesFile simulate_frames(const Scene& scene, const SceneEgo& ego, const DetectorOptions& options);
// `hjzones frames` as one call (the command line and Python run it): checks the options and the
// output file (`out_name` names it in the message) before anything is read, reads the CommonRoad
// scenario, simulates the frames seen from obstacle `ego` (0: the planning problem's vehicle) and
// writes them to `out`; returns what it wrote.
FramesFile write_simulated_frames(const std::string& scenario, long ego,
                                  const DetectorOptions& options, const std::string& out,
                                  std::string_view out_name = "--out");

// Recall and precision over each subset.
struct DetectionCounts {
  std::int64_t objects = 0, matched = 0, false_alarms = 0;
  double recall() const;     // NaN for no objects
  double precision() const;  // NaN for no matches and no false alarms
};
struct PerceptionMetrics {
  DetectionCounts all, zone, baseline, radius;
  std::int64_t off_grid = 0;  // ground-truth objects outside the zone's modelled box
  int frames = 0;
};
struct FilterOptions {
  double match_radius = 2.0;  // m, finite, > 0
  double radius = 50;         // m, finite, > 0: the plain distance subset
  double margin = 0;          // m, finite: in the zone if V <= margin
  int threads = 0;            // 0..max_threads, 0: all cores
  // Throws std::invalid_argument naming the field of a value out of its range.
  void validate() const;
};
// Throws std::runtime_error for a frame without a lane where the zone's maneuver needs one.
PerceptionMetrics evaluate_perception(const Zone& zone, const FramesFile& frames,
                                      const FilterOptions& options = {});

}  // namespace hjzones
