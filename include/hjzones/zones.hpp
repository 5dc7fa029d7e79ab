// Maneuver-aware safety zones (docs/zones.md): the ego maneuver value
// V_E, its lifting onto the joint grid, the temporal convolution (fused single pass, or the
// paper's sweep over K collision times) and the baseline zone.
#pragma once

#include <atomic>
#include <cmath>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hjzones/aligned_array.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/slab.hpp"
#include "hjzones/solve_summary.hpp"

namespace hjzones {

enum class ConvolutionMethod { Fused, Sweep };
std::string_view to_string(ConvolutionMethod m);
ConvolutionMethod parse_method(std::string_view s);

// The state of an unfinished zone computation, from which it finishes bit for bit. Arrays are
// in the engine's storage order, described by `axes`.
struct ZoneCheckpoint {
  std::string phase;           // "zone" (fused solve), "sweep", "baseline"
  int sweep_index = 0;         // sweep: the collision time k being solved
  double time = 0;             // time-to-go reached by the current solve
  std::vector<Axis> axes;      // storage order of the arrays
  std::vector<float> current;  // the current solve's values
  std::vector<float> zone;     // sweep: the minimum so far; phase "baseline": the finished zone
};

// How to run a zone computation; what to compute (horizon, completion, the sweep's K, the ego
// snapshots, the scheme) is the Scenario's.
struct ZoneOptions {
  ConvolutionMethod method = ConvolutionMethod::Fused;
  bool baseline = false;  // also compute the zone without the maneuver constraint
  // Progress of each phase ("ego", "zone", "baseline", "zone k/K").
  std::function<void(const std::string& phase, const StepInfo&)> on_step;
  const std::atomic<bool>* stop_requested = nullptr;
  // Checkpoints: every `checkpoint_every_seconds` of wall time (0: never on time), when
  // interrupted, and when the baseline phase starts. `resume` continues from one.
  std::function<void(const ZoneCheckpoint&)> on_checkpoint;
  double checkpoint_every_seconds = 0;
  const ZoneCheckpoint* resume = nullptr;
  // > 0: every joint solve stops after this many steps (StopReason::MaxSteps), for benchmarks.
  int joint_max_steps = 0;
  // > 0: the most memory (bytes) the computation may plan for on one rank (or one process), on
  // top of the machine's: a scheduler's limit, or a node's memory shared by several ranks.
  double memory_per_rank_bytes = 0;
  // A distributed computation (slab.hpp; mpi_comm.hpp over MPI): every rank of `comm` calls
  // compute_zone with the same scenario and options, solves its slab of the joint grid (the ego
  // on every rank) and returns its own block of the results (ZoneValues::block), which
  // write_zone_file writes rank by rank: no rank holds the whole grid. Checkpoints then hold each
  // rank's slab. Null: one process.
  SlabComm* comm = nullptr;

  void validate() const;  // names the field
};

struct ZoneSummary {
  SolveSummary ego, zone, baseline;  // zone: steps, stages and time summed over the sweep's solves
  int zone_solves = 0;               // backward joint solves for the zone (1 fused, K sweep)
  double wall_seconds = 0;
  StopReason reason = StopReason::ReachedHorizon;

  // Two lines: each phase's steps and time, the total and the process's peak memory.
  std::string report() const;
};

struct ZoneValues {
  std::vector<float> zone;      // V: zone = {V <= 0}
  std::vector<float> baseline;  // empty unless requested
  // The nodes zone and baseline hold (grid.hpp), in the joint model's axis order: the whole grid
  // for one process; this rank's nodes of the axes the solve is split along for a distributed
  // computation (a block of the joint system's first two stored axes; slab.hpp).
  GridBlock block;
  ZoneSummary summary;
};

// What a zone computation takes, estimated before anything grid-sized is allocated.
struct ZonePlan {
  std::int64_t joint_points = 0, ego_points = 0;
  double ego_dt = 0, joint_dt = 0;  // the CFL steps of the ego and the joint solves (s)
  double ego_steps = 0;
  double zone_steps = 0;      // fused: one solve; sweep: summed over its K solves
  double baseline_steps = 0;  // 0 without a baseline
  double peak_bytes = 0;      // upper bound of the arrays held at once (this rank's)
  int ranks = 1;              // of a distributed computation (ZoneOptions::comm)
  // The ranks that share this rank's machine (1 for one process) and their planned peaks (the
  // arrays plus what each process holds already) summed: what the machine's memory must hold.
  int machine_ranks = 1;
  double machine_peak_bytes = 0;
  // How the ranks cut the joint grid (slab.hpp), e.g. "2 x 2 ranges of y_E x y_C"; empty for one
  // process.
  std::string split;

  // One line: the steps of each phase, the joint step, and the peak memory (the arrays plus what
  // the process holds already; with several ranks on this machine, theirs together) against the
  // memory available now.
  std::string report() const;
  // Whether that peak (this machine's ranks' together) exceeds the memory available now (the
  // computation may swap).
  bool exceeds_available_memory() const;
};
// Throws std::invalid_argument naming the field for invalid scenario or options. Collective with
// options.comm: every rank calls it (the machine's figures are summed over its ranks).
ZonePlan plan_zone(const Scenario& scenario, const ZoneOptions& options);
// Throws std::invalid_argument with the figures when the plan needs more memory than the machine
// has (this rank's, or the ranks' on this machine together) or than
// options.memory_per_rank_bytes, or more steps in a phase than the scenario's solver.step_limit.
void check_zone_plan(const ZonePlan& plan, const Scenario& scenario, const ZoneOptions& options);

// Computes the zone of a scenario on its grid (scenario.axes, joint order), its values lowered by
// scenario.zone_margin() (the baseline's by scenario.baseline_margin()). Refuses, before
// allocating, a plan that check_zone_plan refuses.
ZoneValues compute_zone(const Scenario& scenario, const ZoneOptions& options = {});

// The clearance c(z) = max(0, d(z) - collision_radius) of a joint state of the scenario's
// maneuver (value_margin.hpp), d its centre distance.
double clearance(const Scenario& scenario, std::span<const double> state);
// The largest clearance on the scenario's box (at one of its corners: the centre distance is
// convex in the joint state), where a local margin is largest.
double largest_clearance(const Scenario& scenario);
// Lowers each value of a dataset on the scenario's grid (row-major, scenario.axes; or a block of
// it) by the margin at its node, m(z) = uniform + per_clearance c(z); raise_by_margin undoes it
// (the raw values). Throws std::invalid_argument for a dataset of another size.
void lower_by_margin(const Scenario& scenario, std::span<float> values, const ValueMargin& margin,
                     const std::optional<GridBlock>& block = std::nullopt);
void raise_by_margin(const Scenario& scenario, std::span<float> values, const ValueMargin& margin,
                     const std::optional<GridBlock>& block = std::nullopt);
// Both datasets of values.block (an empty baseline is left alone): the value margins of a
// calibrated zone and baseline (calibration.hpp), which compute applies for the [collision]
// margins.
void lower_values(const Scenario& scenario, ZoneValues& values, const ValueMargin& zone,
                  const ValueMargin& baseline);

// Fraction of grid nodes with value <= 0.
double zone_fraction(std::span<const float> values);
// The same on the slice x_k = 0 for every k in `fixed` (values on the grid of `axes`, row-major):
// over the nodes of the other axes, V interpolated multilinearly across the fixed axes from the
// nodes around 0. NaN if 0 lies outside a fixed axis.
double start_slice_fraction(const std::vector<Axis>& axes, std::span<const float> values,
                            const std::vector<int>& fixed);

// Non-periodic axes on whose lower or upper face the zone (value <= 0) touches the grid's
// boundary, skipping `physical` axes whose bounds are model limits (speeds) and the `closed`
// faces (closed_faces). `values` on a block of the grid count the block's nodes of each face
// (a distributed computation sums them over its ranks).
struct GridFace {
  std::string axis;
  bool upper;
  bool operator==(const GridFace&) const = default;
};
struct BoundaryContact {
  std::string axis;
  bool upper;
  std::int64_t nodes;  // nodes of that face inside the zone
};
// A coordinate `name` = plus - minus of two joint axes, which a baseline solved on reduced
// coordinates has as its own axis (the lane frame's y_R = y_C - y_E): its lower face is the joint
// grid's nodes with `plus` at its first node and `minus` at its last, its upper face the reverse.
struct DifferenceAxis {
  std::string name, plus, minus;
  bool operator==(const DifferenceAxis&) const = default;
};
// `differences`: such coordinates, whose faces are counted too, after the axes'.
std::vector<BoundaryContact> boundary_contacts(const std::vector<Axis>& axes,
                                               std::span<const float> values,
                                               const std::vector<std::string>& physical,
                                               const std::vector<GridFace>& closed = {},
                                               const std::optional<GridBlock>& block = {},
                                               const std::vector<DifferenceAxis>& differences = {});

// The faces of the joint grid beyond which the zone's maneuver forbids the ego to go (its path
// constraint holds there whatever the other coordinates: a heading limit or a rail end at the
// psi_E bounds). The zone is not cut off there; the baseline, which drops the maneuver, is.
std::vector<GridFace> closed_faces(const Scenario& scenario);
// The faces of the joint grid that do not cut off the baseline: both ego heading faces where the
// baseline is solved over the whole circle of headings (every maneuver's free ego), and both
// faces of the axes its reduced coordinates combine (the lane frame's y_E and y_C), else none.
std::vector<GridFace> baseline_closed_faces(const Scenario& scenario);
// The baseline's reduced coordinates that combine two joint axes, whose faces cut it off instead
// (the lane frame's y_R = y_C - y_E); none where it is solved on the joint grid's coordinates.
std::vector<DifferenceAxis> baseline_difference_axes(const Scenario& scenario);

}  // namespace hjzones
