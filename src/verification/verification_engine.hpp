// What the protocol (verify.cpp) and the counterexample search (falsify.cpp) share: a zone
// file's maneuver, model and dataset, generic over the maneuver.
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <fmt/format.h>

#include "hjzones/verification.hpp"
#include "hjzones/zone.hpp"
#include "hjzones/zones.hpp"
#include "verification/verification_ranks.hpp"
#include "zones/baseline_grid.hpp"
#include "zones/baseline_model.hpp"

namespace hjzones::detail {

// Throws std::invalid_argument if `dataset` is the baseline and the zone holds none.
inline void check_dataset(const Zone& z, ZoneDataset dataset) {
  if (dataset == ZoneDataset::Baseline && !z.has_baseline())
    throw std::invalid_argument(
        "--dataset baseline: the zone file holds no baseline (compute it with --baseline)");
}

// A dataset of a zone file and Sim, the joint model it is simulated on: the one it was solved on
// (baseline_model.hpp), the maneuver's joint model or, for the baseline of a Model with a
// `free_joint` (the turn's), that one. visit_checker picks it; the instruments are generic.
template <class M, class Sim = typename M::Joint>
struct Checker {
  using Maneuver = M;
  using Model = typename M::Model;
  using Joint = Sim;  // the joint model simulated
  // The ego off its maneuver (the turn's baseline, off its rail; the lane change's, its heading
  // unlimited): its heading axis is periodic in the model's solve, not a face of the modelling
  // box.
  static constexpr bool free_ego = !std::is_same_v<Sim, typename M::Joint>;
  static_assert(!free_ego || std::is_same_v<Sim, typename BaselineModel<Model>::type>);
  // The free ego's runs in the protocol hold each of its Model's free_steerings (the turn: the
  // rail's trajectories are not the free ego's); without them it drives the maneuver's reference
  // trajectories (the lane change's: free paths of its ego already).
  static constexpr bool steered_ego = free_ego && requires(const Model& m) { m.free_steerings(); };
  static constexpr int NJ = Joint::dimension;
  static constexpr int NE = int(Joint::ego_axes.size());
  using State = std::array<double, std::size_t(NJ)>;
  using EgoState = std::array<double, std::size_t(NE)>;

  const M& maneuver;
  const Zone& zone_file;  // read through the one interpolator (zone.hpp)
  const Scenario& scenario;
  Model model;
  ZoneDataset dataset;
  bool zone;  // the maneuver zone (else the baseline)
  const std::vector<Axis>& axes;
  std::vector<GridFace> closed;  // for the zone: the faces its maneuver forbids the ego to cross

  // A pair of faces of the modelling box: the coordinate sum_k coefficient[k] z_k between lower
  // and upper, reported as joint axis `axis`. One per free joint axis, but the free ego's heading;
  // for a baseline solved on reduced coordinates (baseline_model.hpp) one per reduced coordinate
  // instead: the lane frame's y_R = y_C - y_E spans [lower_C - upper_E, upper_C - lower_E] at the
  // finer spacing (the reduced solve's own axis, baseline_grid.hpp), and the box's y_E and y_C
  // bounds are no faces of its model (its range is reported as y_C, the difference's first term).
  struct BoxRange {
    std::array<int, std::size_t(NJ)> coefficient{};
    double lower = 0, upper = 0, spacing = 1;
    int axis = 0;
    double coordinate(const State& z) const {
      double r = 0;
      for (int k = 0; k < NJ; ++k) r += coefficient[std::size_t(k)] * z[std::size_t(k)];
      return r;
    }
  };
  std::vector<BoxRange> box = box_ranges(axes);

  Checker(const M& m, const Zone& f, ZoneDataset d, bool safety_buffer)
      : maneuver(m),
        zone_file(f),
        scenario(f.scenario()),
        model(m.model(scenario.ego, scenario.contender,
                      scenario.collision_radius + (safety_buffer ? scenario.safety_buffer : 0))),
        dataset(d),
        zone(d == ZoneDataset::Zone),
        axes(f.axes()),
        closed(zone ? closed_faces(scenario) : std::vector<GridFace>{}) {
    check_dataset(f, d);
    if (free_ego && zone) throw std::logic_error("the maneuver zone is checked on its own model");
  }

  const Joint& joint() const {
    if constexpr (free_ego)
      return BaselineModel<Model>::of(model);
    else
      return model.joint;
  }
  // Whether axis k bounds the modelling box: a free axis of the maneuver but the free ego's
  // heading (the file's psi_E range is a window onto the periodic solve).
  static constexpr bool box_axis(int k) {
    if constexpr (free_ego)
      if (k == Joint::ego_heading_axis) return false;
    return M::axes[std::size_t(k)].role == AxisRole::Free;
  }
  static std::vector<BoxRange> box_ranges(const std::vector<Axis>& ax) {
    auto last = [&](int k) { return ax[std::size_t(k)].coordinate(ax[std::size_t(k)].points - 1); };
    std::vector<BoxRange> out;
    auto copy = [&](int k) {
      if (!box_axis(k)) return;
      BoxRange b{{}, ax[std::size_t(k)].lower, last(k), ax[std::size_t(k)].spacing(), k};
      b.coefficient[std::size_t(k)] = 1;
      out.push_back(b);
    };
    if constexpr (free_ego && !std::is_same_v<typename Reduction<Joint>::type, Joint>) {
      for (const auto& row : Reduction<Joint>::matrix) {
        if (const int k = copied_axis(row); k >= 0) {
          copy(k);
          continue;
        }
        const auto [plus, minus] = difference_terms(row);
        const Axis &a = ax[std::size_t(plus)], &b = ax[std::size_t(minus)];
        BoxRange r{{},
                   a.lower - last(minus),
                   last(plus) - b.lower,
                   std::min(a.spacing(), b.spacing()),
                   plus};
        r.coefficient[std::size_t(plus)] = 1, r.coefficient[std::size_t(minus)] = -1;
        out.push_back(r);
      }
    } else {
      for (int k = 0; k < NJ; ++k) copy(k);
    }
    return out;
  }

  double zone_value(const State& z) const {
    return zone_file.value_on_grid(std::span<const double>(z.data(), z.size()), dataset);
  }
  static State to_state(const std::vector<double>& v) {
    if (v.size() != std::size_t(NJ))
      throw std::invalid_argument(
          fmt::format("a state of the {} zone has {} coordinates, got {}", M::name, NJ, v.size()));
    State z;
    for (int k = 0; k < NJ; ++k) z[std::size_t(k)] = v[std::size_t(k)];
    return z;
  }
  // The completion levels E_k of an ego trajectory's states; -infinity for the baseline, which
  // asks for no completion.
  std::vector<double> completion(std::span<const EgoState> ego) const {
    if (!zone) return std::vector<double>(ego.size(), -std::numeric_limits<double>::infinity());
    return completion_levels(model, ego, scenario.completion);
  }
  double collision(const State& z) const { return model.collision(trig_point<NJ>(z)); }
  // The first free axis of the modelling box that the trajectory leaves at a state up to and
  // including `last` (the first such state's), -1 if it stays inside.
  int leaving_axis(const std::vector<State>& states, std::size_t last) const {
    for (std::size_t i = 0; i <= last && i < states.size(); ++i)
      for (const BoxRange& b : box) {
        const double x = b.coordinate(states[i]);
        if (x < b.lower || x > b.upper) return b.axis;
      }
    return -1;
  }
  // How far the trajectory goes beyond the modelling box at a state up to and including `last`:
  // the largest excess over a box range, in its grid spacings; 0 if it stays inside.
  double box_excess(const std::vector<State>& states, std::size_t last) const {
    double out = 0;
    for (std::size_t i = 0; i <= last && i < states.size(); ++i)
      for (const BoxRange& b : box) {
        const double x = b.coordinate(states[i]);
        out = std::max(out, std::max(b.lower - x, x - b.upper) / b.spacing);
      }
    return out;
  }
  // Within one grid spacing of a face of the modelling box: a box axis (a non-periodic axis that is
  // not a speed, whose bounds are model limits, not the box's), and, for the zone, not a closed
  // face (closed_faces: there the zone's model is not cut off but complete).
  bool at_box_face(const State& z) const {
    for (const BoxRange& b : box) {
      const std::string& name = axes[std::size_t(b.axis)].name;
      const double x = b.coordinate(z);
      const double cell = b.spacing * (1 - 1e-9);  // the first interior node is not at the face
      if ((x - b.lower < cell && open(name, false)) || (b.upper - x < cell && open(name, true)))
        return true;
    }
    return false;
  }
  bool open(const std::string& axis, bool upper) const {
    return std::find(closed.begin(), closed.end(), GridFace{axis, upper}) == closed.end();
  }

  // Both vehicles' world poses along a joint trajectory, the ego's position integrated from its
  // world heading and speed (trapezoid rule; the lane frame's state has no ego position along
  // the road, the free ego none on its rail), the contender placed by the joint state relative
  // to it.
  WorldRun world_run(const JointTrajectory<NJ>& tr, const TrajectoryValue& value) const {
    WorldRun out;
    out.step = tr.step;
    out.value = value;
    const Frame origin{0, 0, 0};
    double ex = 0, ey = 0;
    for (std::size_t k = 0; k < tr.states.size(); ++k) {
      const WorldPoses p = maneuver.world_poses(tr.states[k], origin);
      if (k == 0) {
        ex = p.ego.x, ey = p.ego.y;
      } else {
        const Pose& q = out.ego.back();
        ex += tr.step / 2 * (q.speed * std::cos(q.heading) + p.ego.speed * std::cos(p.ego.heading));
        ey += tr.step / 2 * (q.speed * std::sin(q.heading) + p.ego.speed * std::sin(p.ego.heading));
      }
      out.ego.push_back({ex, ey, p.ego.heading, p.ego.speed});
      out.contender.push_back({ex + p.contender.x - p.ego.x, ey + p.contender.y - p.ego.y,
                               p.contender.heading, p.contender.speed});
    }
    return out;
  }
};

// body(i) for every i in [0, n) of this rank (owns, verification_ranks.hpp: all of them without
// `comm`) whose finished[i] is 0, on `threads` threads (0: all), then finished[i] = 1;
// progress(finished count, this rank's count) after each item, from one thread at a time, false
// stopping the loop. The first exception a body throws stops it too and is rethrown after it, on
// every rank (RanksRefused where another rank threw). Returns whether the loop was stopped, on
// any rank, before every item was finished; the caller gathers the ranks' items.
template <class Body>
bool for_each_item(std::int64_t n, int threads, std::vector<char>& finished,
                   const VerificationProgress& progress, Body body, SlabComm* comm = nullptr) {
  std::int64_t mine = 0, finished_mine = 0;
  for (std::int64_t i = 0; i < n; ++i)
    if (owns(comm, i)) ++mine, finished_mine += finished[std::size_t(i)];
  std::atomic<std::int64_t> done{finished_mine};
  std::atomic<bool> stop{false};
  std::mutex report;
  std::exception_ptr error;
  const int team = team_size(threads, "verification");
#pragma omp parallel for schedule(dynamic, 1) num_threads(team)
  for (std::int64_t i = 0; i < n; ++i) {
    if (stop.load(std::memory_order_relaxed) || finished[std::size_t(i)] || !owns(comm, i))
      continue;
    try {
      body(i);
      finished[std::size_t(i)] = 1;
    } catch (...) {  // an exception must not leave the parallel region
      std::lock_guard<std::mutex> lock(report);
      if (!error) error = std::current_exception();
      stop = true;
    }
    const std::int64_t d = ++done;
    if (progress && report.try_lock()) {
      if (!progress(d, mine)) stop = true;
      report.unlock();
    }
  }
  check_on_all_ranks(comm, [&] {
    if (error) std::rethrow_exception(error);
  });
  return any_rank(comm, stop);
}

// Items [0, n) of every rank on every rank, after for_each_item: each rank writes its finished
// items (put(writer, i)), and every rank reads every rank's (take(reader), which sets the item and
// returns its index), so that `finished` and the items are the one process's.
template <class Put, class Take>
void gather_items(SlabComm* comm, std::int64_t n, std::vector<char>& finished, Put put, Take take) {
  if (!distributed(comm)) return;
  std::vector<double> mine;
  RecordWriter w{mine};
  for (std::int64_t i = 0; i < n; ++i)
    if (owns(comm, i) && finished[std::size_t(i)]) put(w, i);
  const std::vector<double> all = gather_to_all(comm, mine);
  RecordReader r{all};
  while (!r.done()) finished[std::size_t(take(r))] = 1;
}

// f(maneuver) for the zone file's maneuver.
template <class F>
decltype(auto) visit_maneuver(const Zone& f, F&& fn) {
  return std::visit([&](const auto& m) -> decltype(auto) { return fn(m); }, f.scenario().maneuver);
}

// f(checker) for the zone file's dataset, simulated on the model it was solved on: the one place
// that picks the free ego (the baseline of a Model with a `free_joint`).
template <class F>
decltype(auto) visit_checker(const Zone& f, ZoneDataset dataset, bool safety_buffer, F&& fn) {
  return visit_maneuver(f, [&](const auto& m) -> decltype(auto) {
    using M = std::decay_t<decltype(m)>;
    using Base = BaselineModel<typename M::Model>;
    if constexpr (Base::free)
      if (dataset == ZoneDataset::Baseline)
        return fn(Checker<M, typename Base::type>(m, f, dataset, safety_buffer));
    return fn(Checker<M>(m, f, dataset, safety_buffer));
  });
}

}  // namespace hjzones::detail
