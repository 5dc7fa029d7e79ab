// Completeness of a zone file, checked by simulation with exactly the zone's models
// (simulation.hpp): the paper's protocol (verify_zone: a fixed ego trajectory that completes the
// maneuver against an adversarial MPC contender, adversary.hpp, from a lattice of initial
// states at the maneuver's start) and a two-player counterexample search (falsify_zone: both
// vehicles' inputs optimised from states outside the zone). docs/verification.md says how to
// read their tables.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hjzones/adversary.hpp"
#include "hjzones/simulation.hpp"
#include "hjzones/slab.hpp"
#include "hjzones/zone.hpp"

namespace hjzones {

// The zone's prediction at a state against what the simulation observed.
enum class TrialClass { TruePositive, TrueNegative, FalsePositive, FalseNegative };
std::string_view to_string(TrialClass c);  // "TP", "TN", "FP", "FN"

// Called with (finished, total) now and then from one thread; returning false stops the run,
// which then returns the finished part (interrupted = true).
using VerificationProgress = std::function<bool(std::int64_t, std::int64_t)>;

// The paper's protocol. Initial states: the maneuver's start (psi_E = 0, and y_E = 0 in the
// lane frame) with the other axes swept over the grid's box: the two position axes (x_R, y_R or
// x_R, y_C) on a rank-1 lattice of the plane that is denser near the ego (trial_lattice.hpp),
// repeated on every combination of `headings` contender headings, `ego_speeds` and
// `contender_speeds` speeds (cell midpoints). From each state the ego drives each of its
// maneuver's reference trajectories (one per profile) against a fresh MPC contender; the
// simulation observes a collision if one of these runs has J <= 0 (J_baseline for the
// baseline). On the baseline of a maneuver whose baseline frees the ego off its path (the turn's,
// off its rail) the ego drives each profile's acceleration at each of its Model's free_steerings
// (the rail's turn, straight on, the mirrored turn): three runs per profile.
struct VerifyOptions {
  int trials = 22944;  // initial states, rounded up to a whole number of lattice planes
  int headings = 8, ego_speeds = 4, contender_speeds = 3;  // values per swept slice axis (>= 1)
  std::vector<double> profiles;  // the reference trajectory's parameter per run; empty: the
                                 // maneuver's default_profiles
  std::uint64_t seed = 1;        // the lattice's random shift
  ZoneDataset dataset = ZoneDataset::Zone;
  bool safety_buffer = false;  // collide at collision_radius + safety_buffer, not the radius
  ContenderMpcOptions mpc;
  int threads = 0;  // 0: all cores; the results do not depend on it

  // Throws std::invalid_argument naming the field and the violated constraint.
  void validate() const;
};

struct Trial {
  std::int64_t index = 0;     // in the lattice
  std::vector<double> state;  // joint coordinates at t = 0
  double zone_value = 0;      // the dataset's V at the state, interpolated multilinearly
  bool observed = false;      // a run collided (and then completed, for the zone)
  int profile = -1;           // the run with the smallest J (the first to collide if one did)
  int steering = -1;          // that run's steering choice (VerifyResult::steerings) for a free
                              // ego; -1 for an ego on its maneuver's reference trajectory
  double value = 0;           // that run's J (J_baseline for the baseline)
  double closest_distance = 0, closest_time = 0;  // that run's closest approach (m, s)
  int completing_runs = 0;   // runs whose ego completes the maneuver within the horizon
  bool at_box_face = false;  // within one cell of a box face (SearchedState::at_box_face)
  int leaving_axis = -1;     // where that run, if it collided, first left the box before the
                             // collision (Counterexample::leaving_axis); -1: it stayed inside
  bool leaves_box() const { return leaving_axis >= 0; }
  bool predicted() const { return zone_value <= 0; }
  TrialClass classify() const;
};

struct VerifySummary {
  std::string dataset, maneuver;
  std::int64_t trials = 0;
  std::int64_t runs = 0;  // runs simulated by this call (a trial stops at its first collision;
                          // a run whose ego cannot complete the maneuver is not simulated)
  std::int64_t completing = 0;           // trials with a run whose ego completes the maneuver
  std::array<std::int64_t, 4> counts{};  // by TrialClass
  double false_negative_mean = 0, false_negative_max = 0;  // zone values of the FN (0 if none)
  std::int64_t face_false_negatives = 0;                   // FN within a cell of a box face
  std::int64_t leaving_false_negatives = 0;                // FN whose run leaves the box
  double inside_false_negative_max = 0;  // the largest zone value of the FN that stay inside
  double seconds = 0;
  bool interrupted = false;
  // No trial had a run whose ego completes the maneuver (profiles it cannot drive): no run was
  // simulated, and the table's "0 false negatives" verifies nothing.
  bool verified_nothing() const { return trials > 0 && completing == 0; }
  std::string report() const;  // Table I with the paper's figures beside it
};

struct VerifyResult {
  std::vector<std::string> axis_names;  // the state's columns
  std::vector<double> profiles;
  std::string profile_name;
  std::vector<double> steerings;  // the free ego's steering angles (rad), each run at every
                                  // profile; empty where the ego drives its reference trajectory
  std::vector<Trial> trials;      // in lattice order
  VerifySummary summary;
};
// `finished`: trials of an earlier, interrupted run of the same zone and options (read back by
// read_trials_csv), kept instead of simulated again; one whose state differs from the
// lattice's is refused (std::invalid_argument: another zone, seed or lattice).
// `ranks`: the ranks of a distributed job (slab.hpp), every one calling with the same arguments:
// trial i is simulated on rank i mod K, and every rank returns every trial, the one process's
// result (progress counts the rank's own trials).
VerifyResult verify_zone(const Zone& zone, const VerifyOptions& options,
                         const VerificationProgress& progress = {},
                         const std::vector<Trial>& finished = {}, SlabComm* ranks = nullptr);

// One run in the world (for pictures and tests): both vehicles' poses every step, the ego
// starting at the origin with the maneuver's frame on the x axis, and the run's J. `steering`:
// the free ego's choice (Trial::steering); -1 the maneuver's own steering (for the free ego its
// first choice, the rail's).
struct WorldRun {
  double step = 0;
  std::vector<Pose> ego, contender;
  TrajectoryValue value;
};
WorldRun verify_run(const Zone& zone, const VerifyOptions& options,
                    const std::vector<double>& state, int profile, int steering = -1);

// The two-player search for a collision from one state (falsify_zone, and measure_tightness in
// tightness.hpp): both vehicles' inputs, `pieces` constant pieces over the horizon each, are
// optimised for J <= -margin: the constant bang-bang plans first, then NLopt's BOBYQA from the
// best two, then its MLSL (multi-level single linkage on a low-discrepancy sequence, with BOBYQA
// as the local search), within `evaluations` simulations at `search_step`. A plan found is
// re-simulated at the reference step (0.01 s); if J <= 0 there, a collision is possible from the
// state. Each dataset is simulated on the model it was solved on: the ego's steering is searched
// too where that model lets it steer (the lane frame; the turn's baseline, off its rail).
struct PlanSearchOptions {
  int pieces = 4;             // 1..16
  int evaluations = 2000;     // >= 100
  double search_step = 0.05;  // s, in (0, 0.25]
  double margin = 0.05;       // >= 0

  // Throws std::invalid_argument naming `owner`.field and the violated constraint.
  void validate(std::string_view owner) const;
};

// The counterexample search. States: outside the zone (V > 0), the first (1 - random_share) of
// them near its boundary (V <= band), the rest anywhere in the grid's box; at the maneuver's
// start if at_start. A collision found from one of them is a counterexample.
struct FalsifyOptions {
  int states = 2000;
  double band = 3.0;          // > 0
  double random_share = 0.2;  // in [0, 1]
  bool at_start = false;
  PlanSearchOptions search;
  std::uint64_t seed = 1;
  ZoneDataset dataset = ZoneDataset::Zone;
  bool safety_buffer = false;
  int threads = 0;

  void validate() const;
};

struct SearchedState {
  std::int64_t index = 0;  // its draw: the state depends on the seed and this only
  std::vector<double> state;
  double zone_value = 0;
  bool near_boundary = true;  // drawn for the band (else anywhere outside)
  bool at_box_face = false;   // within one cell of a face of the modelling box (a non-periodic
                              // axis that is not a speed), where the grid cuts the zone off
  double best_value = 0;      // the smallest J found (at search_step)
  bool counterexample = false;
  int evaluations = 0;
};

struct Counterexample {
  int searched = 0;        // its position in FalsifyResult::searched
  std::int64_t index = 0;  // its draw (SearchedState::index)
  std::vector<double> state;
  double zone_value = 0;
  // Per piece: (a_E, delta_E, a_C, delta_C); on the turn's rail (its zone) delta_E is the rail's
  // fixed steering.
  std::vector<std::array<double, 4>> inputs;
  double piece_seconds = 0;
  TrajectoryValue value;  // at the reference step
  // The axis along which the trajectory first leaves the modelling box before the collision (its
  // index in the state), -1 if it stays inside: the zone's model, cut off at the box, holds no
  // trajectory that leaves it.
  int leaving_axis = -1;
  bool leaves_box() const { return leaving_axis >= 0; }
  WorldRun run;
};

struct FalsifySummary {
  std::string dataset, maneuver;
  std::int64_t states = 0, near_boundary = 0, counterexamples = 0, near_counterexamples = 0;
  std::int64_t face_counterexamples = 0;     // from a state at a box face (SearchedState)
  std::int64_t leaving_counterexamples = 0;  // leaving the box (Counterexample::leaves_box())
  std::vector<std::pair<std::string, std::int64_t>> leaving_by_axis;  // those, by leaving_axis
  double max_value = 0, mean_value = 0;  // zone values of the counterexamples
  double max_inside_value = 0;           // of those that stay inside the box
  std::vector<std::int64_t> histogram;   // counterexamples by zone value, bins of 0.5 m
  double seconds = 0;
  bool interrupted = false;
  std::string report() const;
};

struct FalsifyResult {
  std::vector<std::string> axis_names;
  std::vector<SearchedState> searched;
  std::vector<Counterexample> counterexamples;  // by index
  FalsifySummary summary;
};
// `ranks`: as verify_zone's, searched state i on rank i mod K.
FalsifyResult falsify_zone(const Zone& zone, const FalsifyOptions& options,
                           const VerificationProgress& progress = {}, SlabComm* ranks = nullptr);

// The joint axes of the position plane (x_R, y_R for the turn; x_R, y_C in the lane frame):
// where the protocol's lattice lies and where the pictures draw.
std::array<int, 2> position_axes(const ManeuverSpec& maneuver);

// CSV files (a header line, then one row per item; written to PATH.tmp and renamed): every
// trial; every searched state; every counterexample with its inputs piece by piece; and the
// counterexamples' world paths (both vehicles' poses at every reference step). Throw
// std::runtime_error naming the path on I/O failure.
void write_trials_csv(const std::string& path, const VerifyResult& result);
// The trials of a CSV file write_trials_csv wrote, whose state columns must be `axis_names`;
// std::runtime_error naming the file and line for anything else. Numbers are written in their
// shortest round-trip form, so the trials read back equal those written.
std::vector<Trial> read_trials_csv(const std::string& path,
                                   const std::vector<std::string>& axis_names);
void write_searched_csv(const std::string& path, const FalsifyResult& result);
void write_counterexamples_csv(const std::string& path, const FalsifyResult& result);
void write_counterexample_paths_csv(const std::string& path, const FalsifyResult& result);

}  // namespace hjzones
