// The zone computation for one maneuver's model (maneuver.hpp says what a model provides),
// generic over its ego and joint systems. The joint grid is stored in the joint system's
// `storage_order` (the longest axis last, so that the solver's lines are long); results are
// returned in the joint model's axis order. With a constraint c (reach-avoid), the ego's solve
// holds V_E >= c: from the collision on, the ego keeps c <= 0 until it completes the maneuver.
// Before the collision its path is not constrained: a superset of the constrained zone, chosen
// because the joint grid resolves a narrow constraint set (an emergency stop's lane, 2 dy wide,
// is 3 nodes of y_E) too coarsely for the dissipation (on the emergency stop's demo grid the
// joint constraint shrank the zone from 10.3 % to 0.3 % of the grid). A path constraint p (the
// lane-frame maneuvers' heading limit) is held from the start: on V_E like c, and on the joint
// solve by its cell minimum over the joint nodes' ego cells (a node is admissible if some ego state
// of its cell is), so that no trajectory counts that leaves the constraint set on its way.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "baseline_grid.hpp"
#include "baseline_model.hpp"
#include "hjzones/cell_minimum.hpp"
#include "hjzones/detail/stage_kernel.hpp"
#include "hjzones/permuted_system.hpp"
#include "hjzones/solve.hpp"
#include "hjzones/zones.hpp"

namespace hjzones::detail {

// Calls f(line of the stored array, global indices of axes 0..N-2) for every grid line a slab
// stores (owned and ghost), lines shared among `threads` OpenMP threads.
template <int N, class F>
void for_each_stored_line(const Grid<N>& grid, const Slab& slab, int threads, F&& f) {
  const LineBox<N> box = slab_stored_lines(grid, slab);
  const std::int64_t lines = box.lines();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t line = 0; line < lines; ++line) f(line, box.indices(line));
}

// Fills values[f] = level(point f) over the nodes a slab stores, line by line, in parallel.
template <int N, class F>
void fill_grid(const Grid<N>& grid, const Slab& slab, const AxisTables<float, N>& tab, int threads,
               F&& level, std::span<float> values) {
  const int n = grid.points(N - 1);
  for_each_stored_line(grid, slab, threads, [&](std::int64_t line, const std::array<int, N>& idx) {
    Point<float, N> pt{};
    for (int k = 0; k + 1 < N; ++k) tab.fill(pt, k, idx[k]);
    for (int i = 0; i < n; ++i) {
      tab.fill(pt, N - 1, i);
      values[line * n + i] = level(pt);
    }
  });
}

// V_E at uniform times s_j = j T / (M - 1) (time-to-go), linear in between.
class EgoSnapshots {
 public:
  EgoSnapshots(std::size_t size, int count, double horizon)
      : size_(size), count_(count), horizon_(horizon), data_(size * count) {}
  std::span<float> at_index(int j) { return {data_.data() + j * size_, size_}; }
  double time(int j) const { return horizon_ * j / (count_ - 1); }
  int count() const { return count_; }
  void interpolate(double s, std::span<float> out) const {
    const double t = std::clamp(s / horizon_, 0.0, 1.0) * (count_ - 1);
    const int j = std::min(int(t), count_ - 2);
    const float w = float(t - j);
    const float* a = data_.data() + j * size_;
    const float* b = a + size_;
    for (std::size_t i = 0; i < size_; ++i) out[i] = (1 - w) * a[i] + w * b[i];
  }

 private:
  std::size_t size_;
  int count_;
  double horizon_;
  AlignedArray<float> data_;
};

template <class Model>
class ZoneEngine {
  using Ego = decltype(Model::ego);
  using Joint = decltype(Model::joint);
  static constexpr int NE = Ego::dimension;
  static constexpr int NJ = Joint::dimension;
  static constexpr std::array<int, NE> ego_axes = Joint::ego_axes;
  static constexpr std::array<int, NJ> order = Joint::storage_order;
  static constexpr bool constrained = requires(const Model& m, const Point<float, NE>& p) {
    m.constraint(p);
  };
  static constexpr bool path_capable = requires(const Model& m, const Point<float, NE>& p) {
    m.path_constraint(p);
  };
  static constexpr std::array<int, NJ> position = inverse_order(order);
  using StoredJoint = PermutedSystem<Joint, order>;
  using Base = BaselineModel<Model>;
  using BaseReduction = Reduction<typename Base::type>;
  using Solved = typename BaseReduction::type;  // the system the baseline's solve runs on
  static constexpr int NB = Solved::dimension;
  static constexpr std::array<int, NB> base_order = Solved::storage_order;
  // A baseline of the joint's rank has the joint's axes and layout (the turn's free ego).
  static constexpr bool joint_layout() {
    if constexpr (NB == NJ)
      return base_order == order && Solved::axis_names == Joint::axis_names;
    else
      return true;
  }
  static_assert(joint_layout());
  using StoredBase = PermutedSystem<Solved, base_order>;
  static constexpr bool reduced = !std::is_same_v<Solved, typename Base::type>;

 public:
  ZoneEngine(const Model& model, const Scenario& scenario, const ZoneOptions& opt)
      : model_(model),
        sc_(scenario),
        opt_(opt),
        joint_{model.joint},
        base_joint_{BaseReduction::system(Base::of(model))},
        system_grid_(scenario.axes),
        grid_(stored_axes(scenario.axes, order)),
        base_grid_(stored_axes(base_axes(scenario.axes), base_order)),
        lifted_grid_(ego_grid_axes(scenario.axes, 1)),
        ego_grid_(ego_grid_axes(scenario.axes, scenario.ego_refinement)),
        tab_(grid_),
        base_tab_(base_grid_),
        ego_tab_(ego_grid_),
        slab_(slab_of_grid(grid_, "the zone's joint grid")),
        // Without a baseline its grid is never split (nor may refuse the ranks).
        base_slab_(opt.baseline ? slab_of_grid(base_grid_, "the baseline's grid")
                                : slab_of(slab_shape(base_grid_, 0), 1, 0)),
        ego_slab_(slab_of(slab_shape(ego_grid_, 0), 1, 0)),
        lift_(grid_, order, base_grid_, base_order, BaseReduction::matrix) {
    threads_ = team_size(sc_.solver.threads, "zone computation");
    if constexpr (path_capable) path_ = model.path_constrained();
    for (int j = 0; j < NE; ++j)
      ego_stride_in_joint_[position[ego_axes[j]]] = lifted_grid_.stride(j);
    if (opt.resume) check_resume(*opt.resume);
  }

  // The steps and memory of run(), estimated without allocating anything grid-sized.
  ZonePlan plan() const {
    ZonePlan p;
    p.joint_points = grid_.size();
    p.ranks = opt_.comm ? opt_.comm->ranks() : 1;
    if (p.ranks > 1)
      p.split = slab_.split[1] > 1
                    ? fmt::format("{} x {} ranges of {} x {}", slab_.split[0], slab_.split[1],
                                  grid_.axis(0).name, grid_.axis(1).name)
                    : fmt::format("{} ranges of {}", slab_.split[0], grid_.axis(0).name);
    p.ego_points = ego_grid_.size();
    const StepEstimate ego = estimate_steps(ego_grid_, model_.ego, sc_.solver, ego_problem());
    p.ego_steps = ego.steps;
    p.ego_dt = ego.dt;
    const SolveProblem fused = joint_problem(sc_.horizon, fused_mode());
    const StepEstimate joint = estimate_steps(grid_, joint_, sc_.solver, fused);
    p.joint_dt = joint.dt;
    if (opt_.method == ConvolutionMethod::Fused) {
      p.zone_steps = joint.steps;
    } else {
      const int K = sc_.sweep_collision_times;
      for (int k = 1; k <= K; ++k)
        p.zone_steps += count_steps(joint_problem(sc_.horizon * k / K, ReachMode::Set), joint.dt);
    }
    if (opt_.baseline)
      p.baseline_steps = estimate_steps(base_grid_, base_joint_, sc_.solver,
                                        joint_problem(sc_.horizon, ReachMode::Tube))
                             .steps;
    // Arrays held at once, in joint-grid units J and ego-grid units E (4 bytes a point): the
    // solver's work arrays, the checkpoint's copies of the arrays it saves (when checkpoints are
    // on), and the reordering of the results at the end.
    // J and B: this rank's stored part (the whole grid for one process).
    const double J = 4.0 * double(slab_.stored_size()), E = 4.0 * double(p.ego_points);
    const double B = 4.0 * double(base_slab_.stored_size());  // the baseline's own grid
    // Each rank gathers the whole baseline to lift it when its slab does not hold the zone's nodes.
    const double gathered = gathers() ? 4.0 * double(base_grid_.size()) : 0;
    const double work = sc_.solver.rk_order == 3 ? 2 : 1, copies = opt_.on_checkpoint ? 1 : 0;
    const double ego_phase = E * (2 + work);
    const double zone_phase = opt_.method == ConvolutionMethod::Fused
                                  ? J * (1 + work + copies) + E
                                  : J * (2 + work + 2 * copies) + E;
    // The baseline, its work arrays and checkpoint copy, the finished zone and its copy, and
    // with a grid of its own the baseline lifted onto the zone's nodes (from the gathered one).
    const double baseline_phase = opt_.baseline ? std::max(B * (1 + work + copies), B + gathered) +
                                                      J * (1 + copies + (Base::free ? 1 : 0))
                                                : 0;
    // Every rank reorders its own block of the results (the whole grid for one process).
    const double datasets = opt_.baseline ? 2 : 1;
    const double reorder = J * (datasets + 1);
    // A resumed computation holds the checkpoint it continues from throughout.
    const double resumed =
        opt_.resume ? 4.0 * double(opt_.resume->current.size() + opt_.resume->zone.size()) : 0;
    // The writer's chunk buffers while a checkpoint is written (src/io/chunk_filters.cpp; HDF5's
    // own for a rank's block): 1 MiB chunks, at most 32 of them.
    const double writer = opt_.on_checkpoint ? 32.0 * 1048576 : 0;
    p.peak_bytes = E * sc_.ego_snapshots + resumed + writer +
                   std::max({ego_phase, zone_phase, baseline_phase, reorder});
    return p;
  }

  ZoneValues run() {
    const auto start = std::chrono::steady_clock::now();
    ZoneValues out;
    solve_ego(out.summary);
    if (out.summary.reason == StopReason::ReachedHorizon) {
      if (opt_.method == ConvolutionMethod::Fused)
        fused(out);
      else
        sweep(out);
    }
    if (opt_.baseline && out.summary.reason == StopReason::ReachedHorizon) baseline(out);
    if (opt_.comm && out.summary.reason != StopReason::ReachedHorizon) {
      out.zone.clear(), out.baseline.clear();  // slabs: only the checkpoints hold what was done
    } else {
      to_system_order(out.zone);
      to_system_order(out.baseline);
    }
    out.block = GridBlock::whole(system_grid_.axis_list());
    for (int a = 0; a < 2 && a + 1 < NJ; ++a)
      out.block.begin[std::size_t(order[a])] = slab_.begin[a],
      out.block.end[std::size_t(order[a])] = slab_.end[a];
    out.summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }

 private:
  // The baseline's grid in the solved system's order (baseline_grid.hpp): the zone's, but with a
  // free ego its heading axis over the whole circle, and a reduced system's axes.
  static std::vector<Axis> base_axes(const std::vector<Axis>& joint) {
    int heading = -1;
    if constexpr (Base::free) heading = Solved::ego_heading_axis;
    return baseline_axes(joint, BaseReduction::matrix, Solved::axis_names, heading);
  }
  // Whether each rank gathers the whole baseline to lift it onto its zone slab: unless the
  // baseline's slab holds the same nodes of the cut axes, which it copies from the zone's.
  bool gathers() const {
    if (!opt_.comm || opt_.comm->ranks() == 1) return false;
    bool same = base_slab_.split == slab_.split;
    for (int a = 0; a < 2; ++a) same = same && (slab_.split[a] == 1 || lift_.axis_copied(a));
    return !same;
  }

  // The part of a grid this rank stores: all of it for one process, else its slab (a refusal
  // names the grid, `what`).
  template <int R>
  Slab slab_of_grid(const Grid<R>& g, const char* what) const {
    if (!opt_.comm) return slab_of(slab_shape(g, 0), 1, 0);
    try {
      return solve_slab(g, sc_.solver, opt_.comm->ranks(), opt_.comm->rank());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("{}: {}", what, e.what()));
    }
  }

  // solve() on this rank's slab.
  template <class Sys, int R>
  SolveSummary solve_joint(const Grid<R>& g, const Sys& sys, const SolveProblem& problem,
                           std::vector<float>& v, const SolveHooks<float>& h) const {
    return opt_.comm
               ? solve_distributed(g, sys, sc_.solver, problem, std::span<float>(v), *opt_.comm, h)
               : solve(g, sys, sc_.solver, problem, std::span<float>(v), h);
  }

  template <std::size_t R>
  static std::vector<Axis> stored_axes(const std::vector<Axis>& axes,
                                       const std::array<int, R>& storage) {
    std::vector<Axis> a;
    for (int k : storage) a.push_back(axes[std::size_t(k)]);
    return a;
  }

  // This rank's stored slab (storage_order, ghosts included) -> its owned nodes in the joint
  // model's axis order (ZoneValues::block: system axes order[0] and order[1] cut to the slab's
  // owned nodes; the whole grid for one process): index sum_k (idx_k - begin_k) * s_{order[k]},
  // s the row-major strides of the block's extents in the system's order.
  void to_system_order(std::vector<float>& v) const {
    if (v.empty()) return;
    const int n = grid_.points(NJ - 1);
    std::array<std::int64_t, NJ> cut{}, s{};
    for (int k = 0; k < NJ; ++k) cut[k] = system_grid_.points(k);
    for (int a = 0; a < 2 && a + 1 < NJ; ++a) cut[order[a]] = slab_.owned(a);
    s[NJ - 1] = 1;
    for (int k = NJ - 2; k >= 0; --k) s[k] = s[k + 1] * cut[k + 1];
    std::vector<float> out(std::size_t(slab_.owned_size()));
    const LineBox<NJ> owned = slab_lines(grid_, slab_);
    const std::int64_t lines = owned.lines();
#pragma omp parallel for schedule(static) num_threads(threads_)
    for (std::int64_t line = 0; line < lines; ++line) {
      const std::array<int, NJ> idx = owned.indices(line);
      std::int64_t f = 0;
      for (int k = 0; k + 1 < NJ; ++k) f += (idx[k] - owned.lo[k]) * s[order[k]];
      const std::int64_t last = s[order[NJ - 1]];
      const float* in = v.data() + owned.offset(idx);
      for (int i = 0; i < n; ++i) out[f + i * last] = in[i];
    }
    v.swap(out);
  }

  static std::vector<Axis> ego_grid_axes(const std::vector<Axis>& joint, int refinement) {
    std::vector<Axis> e;
    for (int k : ego_axes) e.push_back(joint[k]);
    return refined_axes(e, refinement);
  }

  // V_E at time-to-go s on the joint grid's ego nodes, each the minimum over its cell of the
  // finer ego grid (cell_minimum.hpp); `fine` is scratch of the fine grid's size.
  void lifted_ego_value(double s, std::vector<float>& fine, std::vector<float>& out) const {
    ego_->interpolate(s, fine);
    cell_minimum(lifted_grid_, ego_grid_, sc_.ego_refinement, fine, out);
  }

  SolveProblem joint_problem(double horizon, ReachMode mode) const {
    SolveProblem o;
    o.horizon = horizon;
    o.mode = mode;
    if (opt_.joint_max_steps > 0) o.max_steps = opt_.joint_max_steps;
    return o;
  }

  // Progress and checkpoint hooks of one solve; `zone` is the array a checkpoint keeps besides
  // the solve's own values (the sweep's minimum so far, or the finished zone).
  SolveHooks<float> hooks(const std::string& label, const std::string& phase, int k,
                          const std::vector<float>* zone) const {
    SolveHooks<float> h;
    if (opt_.on_step) h.on_step = [this, label](const StepInfo& s) { opt_.on_step(label, s); };
    h.stop_requested = opt_.stop_requested;
    if (opt_.on_checkpoint) {
      h.checkpoint_every_seconds = opt_.checkpoint_every_seconds;
      h.on_checkpoint = [this, phase, k, zone](double s, std::span<const float> v) {
        checkpoint(phase, k, s, v, zone);
      };
    }
    return h;
  }

  // The nodes of the arrays a phase's checkpoint holds: the phase's grid, its cut axes cut to
  // the nodes this rank stores.
  std::vector<Axis> checkpoint_axes(const std::string& phase) const {
    return phase == "baseline" ? stored_part(base_grid_, base_slab_) : stored_part(grid_, slab_);
  }
  template <int R>
  static std::vector<Axis> stored_part(const Grid<R>& g, const Slab& s) {
    std::vector<Axis> axes = g.axis_list();
    for (int a = 0; a < 2 && a + 1 < R; ++a) {
      Axis& cut = axes[std::size_t(a)];
      const double lower = cut.coordinate(s.stored_begin[a]),
                   upper = cut.coordinate(s.stored_end[a] - 1);
      if (s.stored(a) < cut.points) cut.lower = lower, cut.upper = upper, cut.points = s.stored(a);
    }
    return axes;
  }

  void checkpoint(const std::string& phase, int k, double s, std::span<const float> v,
                  const std::vector<float>* zone) const {
    ZoneCheckpoint c{phase, k, s, checkpoint_axes(phase), {v.begin(), v.end()}, {}};
    if (zone) c.zone = *zone;
    opt_.on_checkpoint(c);
  }

  void check_resume(const ZoneCheckpoint& c) const {
    const std::string fused = "zone", sweep = "sweep";
    const std::string& mine = opt_.method == ConvolutionMethod::Fused ? fused : sweep;
    if (c.phase != mine && !(c.phase == "baseline" && opt_.baseline))
      throw std::invalid_argument("resume: the checkpoint's phase '" + c.phase +
                                  "' does not belong to this computation (method " +
                                  std::string(to_string(opt_.method)) + ")");
    const bool same = same_nodes(c.axes, checkpoint_axes(c.phase));
    const std::size_t n = slab_.stored_size();
    const Slab& current = c.phase == "baseline" ? base_slab_ : slab_;
    const bool zone_needed = c.phase != "zone";
    if (!same || c.current.size() != std::size_t(current.stored_size()) ||
        (zone_needed && c.zone.size() != n))
      throw std::invalid_argument("resume: the checkpoint's grid differs from the scenario's");
  }

  // The checkpoint to resume this phase from, if any.
  const ZoneCheckpoint* resuming(const std::string& phase) const {
    return opt_.resume && opt_.resume->phase == phase ? opt_.resume : nullptr;
  }
  bool resuming_later_phase() const {
    return opt_.resume && opt_.resume->phase == "baseline";
  }

  SolveProblem resumed(SolveProblem o, const ZoneCheckpoint* r) const {
    if (r) o.start_time = r->time;
    return o;
  }

  void record(ZoneSummary& sum, SolveSummary& into, const SolveSummary& s) {
    into.steps += s.steps, into.stages += s.stages, into.wall_seconds += s.wall_seconds;
    into.final_time = s.final_time, into.last_max_change = s.last_max_change, into.dt = s.dt;
    into.reason = s.reason;
    if (s.reason != StopReason::ReachedHorizon) sum.reason = s.reason;
  }

  SolveProblem ego_problem() const {  // joint_max_steps is for the joint solves only
    SolveProblem o;
    o.horizon = sc_.horizon;
    o.mode = sc_.completion == Completion::ByHorizon ? ReachMode::Tube : ReachMode::Set;
    const EgoSnapshots times(0, sc_.ego_snapshots, sc_.horizon);
    for (int j = 1; j < times.count(); ++j) o.snapshot_times.push_back(times.time(j));
    o.snapshot_times.back() = sc_.horizon;
    return o;
  }

  // V_E by the horizon (tube) or at it (set), snapshots at uniform times-to-go.
  void solve_ego(ZoneSummary& sum) {
    ego_ = std::make_unique<EgoSnapshots>(ego_grid_.size(), sc_.ego_snapshots, sc_.horizon);
    std::span<float> v0 = ego_->at_index(0);
    fill_grid(
        ego_grid_, ego_slab_, ego_tab_, threads_,
        [&](const Point<float, NE>& p) {
          return std::max(model_.completion(p), ego_constraint(p));
        },
        v0);
    std::vector<float> v(v0.begin(), v0.end());
    const SolveProblem o = ego_problem();
    // Not interruptible: it is short, and a stop request then takes effect at the first joint
    // step, which leaves a checkpoint to resume from.
    SolveHooks<float> h;
    if (opt_.on_step) h.on_step = [this](const StepInfo& st) { opt_.on_step("ego", st); };
    int next = 1;
    h.on_snapshot = [&](double, std::span<const float> s) {
      std::copy(s.begin(), s.end(), ego_->at_index(next++).begin());
    };
    if (constrained || path_)
      h.constraint_line = [this](std::span<const int> idx, std::span<float> c) {
        Point<float, NE> pt{};
        for (int k = 0; k + 1 < NE; ++k) ego_tab_.fill(pt, k, idx[k]);
        for (std::size_t i = 0; i < c.size(); ++i) {
          ego_tab_.fill(pt, NE - 1, int(i));
          c[i] = ego_constraint(pt);
        }
      };
    record(sum, sum.ego, solve(ego_grid_, model_.ego, sc_.solver, o, std::span<float>(v), h));
    if constexpr (path_capable)
      if (path_) {
        std::vector<float> fine(ego_grid_.size());
        fill_grid(
            ego_grid_, ego_slab_, ego_tab_, threads_,
            [&](const Point<float, NE>& p) { return model_.path_constraint(p); }, fine);
        path_lifted_.resize(lifted_grid_.size());
        cell_minimum(lifted_grid_, ego_grid_, sc_.ego_refinement, fine, path_lifted_);
      }
  }

  // What V_E holds: c (from the collision on) and p (throughout); -infinity without either.
  float ego_constraint(const Point<float, NE>& p) const {
    float c = -std::numeric_limits<float>::infinity();
    if constexpr (constrained) c = model_.constraint(p);
    if constexpr (path_capable)
      if (path_) c = std::max(c, model_.path_constraint(p));
    return c;
  }

  // The joint solve's path constraint hook (none without one): p lifted, on the storage lines.
  void add_path_constraint(SolveHooks<float>& h) const {
    if (!path_) return;
    h.constraint_line = [this](std::span<const int> idx, std::span<float> c) {
      std::int64_t e = 0;
      for (int k = 0; k + 1 < NJ; ++k) e += idx[k] * ego_stride_in_joint_[k];
      const std::int64_t last = ego_stride_in_joint_[NJ - 1];
      for (std::size_t i = 0; i < c.size(); ++i)
        c[i] = path_lifted_[std::size_t(e + std::int64_t(i) * last)];
    };
  }

  // The zone's target hook, on the storage lines.
  void add_target(SolveHooks<float>& h, const std::vector<float>& ve) const {
    h.target_line = [this, &ve](std::span<const int> idx, std::span<float> g) {
      target_line(idx, ve, g);
    };
  }

  // The target max(V_E lifted, G_col) on the storage line with slow indices idx. Written as a
  // per-point copy of the line's Point, like the stage kernel, so the loop vectorises.
  void target_line(std::span<const int> idx, std::span<const float> ve, std::span<float> g) const {
    Point<float, NJ> pt{};
    std::int64_t e = 0;
    for (int k = 0; k + 1 < NJ; ++k)
      tab_.fill(pt, k, idx[k]), e += idx[k] * ego_stride_in_joint_[k];
    const std::int64_t last = ego_stride_in_joint_[NJ - 1];
    const float* ego = ve.data() + e;
    const int n = int(g.size());
    auto fill = [&](auto ego_at) {
      for (int i = 0; i < n; ++i) {
        Point<float, NJ> q = pt;
        tab_.fill(q, NJ - 1, i);
        g[i] = std::max(ego_at(i), model_.collision(StoredJoint::to_system(q)));
      }
    };
    if (last == 0)  // the contiguous axis is not an ego axis (both shipped models)
      fill([v = ego[0]](int) { return v; });
    else
      fill([&](int i) { return ego[i * last]; });
  }

  // v = max(V_E lifted, G_col) over the nodes this rank stores.
  void assign_target(std::span<const float> ve, std::span<float> v) const {
    const int n = grid_.points(NJ - 1);
    for_each_stored_line(grid_, slab_, threads_, [&](std::int64_t line, const auto& idx) {
      target_line(std::span<const int>(idx.data(), NJ - 1), ve, v.subspan(line * n, n));
    });
  }

  // With completion by the horizon, W is non-increasing in the time-to-go (a solution for
  // horizon s, shifted earlier, is one for s + ds), so the tube's one-sided clamp
  // min(0, H) is consistent with it; it keeps the scheme's dissipation from eroding the zone
  // (without it, the demo turn zone was a third smaller than the baseline even where the turn
  // was already complete). With completion exactly at the horizon W is not monotone: set mode.
  ReachMode fused_mode() const {
    return sc_.completion == Completion::ByHorizon ? ReachMode::Tube : ReachMode::Set;
  }

  void fused(ZoneValues& out) {
    out.summary.zone_solves = 1;
    if (resuming_later_phase()) {
      out.zone = opt_.resume->zone;
      return;
    }
    const ZoneCheckpoint* r = resuming("zone");
    std::vector<float> fine(ego_grid_.size()), ve(lifted_grid_.size());
    if (r) {
      out.zone = r->current;
    } else {
      out.zone.resize(slab_.stored_size());
      lifted_ego_value(0, fine, ve);
      assign_target(ve, out.zone);
    }
    SolveHooks<float> h = hooks("zone", "zone", 0, nullptr);
    h.target_at = [&](double s) { lifted_ego_value(s, fine, ve); };
    add_target(h, ve);
    add_path_constraint(h);
    record(out.summary, out.summary.zone,
           solve_joint(grid_, joint_, resumed(joint_problem(sc_.horizon, fused_mode()), r),
                       out.zone, h));
  }

  // Collision at t_k = k T / K: V^{t_k} solved over [0, t_k] from max(V_E(T - t_k), G_col).
  void sweep(ZoneValues& out) {
    const int K = sc_.sweep_collision_times;
    if (resuming_later_phase()) {
      out.zone = opt_.resume->zone;
      out.summary.zone_solves = K;
      return;
    }
    const ZoneCheckpoint* r = resuming("sweep");
    std::vector<float> fine(ego_grid_.size()), ve(lifted_grid_.size()), v(slab_.stored_size());
    out.zone.assign(v.size(), std::numeric_limits<float>::infinity());
    int k0 = 0;
    if (r) k0 = r->sweep_index, out.zone = r->zone, v = r->current;
    for (int k = k0; k <= K && out.summary.reason == StopReason::ReachedHorizon; ++k) {
      const double t = sc_.horizon * k / K;
      const bool resume_k = r && k == k0;
      if (!resume_k) {
        lifted_ego_value(sc_.horizon - t, fine, ve);
        assign_target(ve, v);
      }
      if (k > 0) {
        const std::string label = "zone " + std::to_string(k) + "/" + std::to_string(K);
        SolveHooks<float> h = hooks(label, "sweep", k, &out.zone);
        add_path_constraint(h);
        record(
            out.summary, out.summary.zone,
            solve_joint(grid_, joint_,
                        resumed(joint_problem(t, ReachMode::Set), resume_k ? r : nullptr), v, h));
        ++out.summary.zone_solves;
      }
      if (out.summary.reason != StopReason::ReachedHorizon) break;
      for (std::size_t i = 0; i < v.size(); ++i) out.zone[i] = std::min(out.zone[i], v[i]);
    }
    if (r) out.summary.zone_solves = K;
  }

  // Without the maneuver: the reach tube of the collision set, on the baseline's model and grid,
  // then lifted onto the zone's nodes if that grid is its own.
  void baseline(ZoneValues& out) {
    const ZoneCheckpoint* r = resuming("baseline");
    std::vector<float> v;
    if (r) {
      v = r->current;
    } else {
      v.resize(base_slab_.stored_size());
      fill_grid(
          base_grid_, base_slab_, base_tab_, threads_,
          [&](const auto& p) {
            return model_.collision(BaseReduction::joint_point(StoredBase::to_system(p)));
          },
          std::span<float>(v));
      // The zone is finished: keep it, whatever happens to the baseline solve.
      if (opt_.on_checkpoint) keep_zone(v, out.zone);
    }
    SolveHooks<float> h = hooks("baseline", "baseline", 0, &out.zone);
    if (opt_.on_checkpoint)
      h.on_checkpoint = [&](double t, std::span<const float> now) { keep_zone(now, out.zone, t); };
    record(out.summary, out.summary.baseline,
           solve_joint(base_grid_, base_joint_,
                       resumed(joint_problem(sc_.horizon, ReachMode::Tube), r), v, h));
    if constexpr (Base::free)
      out.baseline = lifted(v);
    else
      out.baseline.swap(v);
  }

  // A checkpoint during the baseline's solve (values `now` at time-to-go t). A checkpoint holds
  // arrays of one grid, so a baseline on a grid of its own is not saved: the checkpoint is then
  // the finished zone, as its own phase at the horizon, and a resume solves the baseline anew.
  void keep_zone(std::span<const float> now, const std::vector<float>& zone, double t = 0) const {
    if constexpr (!Base::free)
      checkpoint("baseline", 0, t, now, &zone);
    else if (opt_.method == ConvolutionMethod::Fused)
      checkpoint("zone", 0, sc_.horizon, zone, nullptr);
    else
      checkpoint("sweep", sc_.sweep_collision_times, sc_.horizon, zone, &zone);
  }

  // The free baseline `v` (this rank's slab of base_grid_) at the zone's stored nodes
  // (baseline_grid.hpp), from the whole baseline gathered on every rank where the slabs' nodes
  // differ. A tube never lies above its target; the lift of a reduced baseline would, where it
  // interpolates a reduced coordinate across the target's minimum (the centre distance's, at
  // y_R = 0: on the lane change demo between the y_R nodes at -0.6 and 0.6 m, -4.82 m where the
  // target is -5.42 m), so each of its nodes keeps at most its target's value.
  std::vector<float> lifted(const std::vector<float>& v) const {
    std::vector<float> all;
    if (gathers()) {
      all.resize(std::size_t(base_grid_.size()));
      opt_.comm->gather_owned_to_all(v.data(), sizeof(float),
                                     slab_shape(base_grid_, ghost_width(sc_.solver.scheme)),
                                     all.data());
    }
    const std::span<const float> base = gathers() ? std::span<const float>(all) : v;
    const LineBox<NB> layout =
        gathers() ? LineBox<NB>::whole(base_grid_) : slab_stored_lines(base_grid_, base_slab_);
    const int n = grid_.points(NJ - 1);
    std::vector<float> out(std::size_t(slab_.stored_size()));
    for_each_stored_line(grid_, slab_, threads_, [&](std::int64_t line, const auto& idx) {
      float* o = out.data() + line * n;
      lift_.lift_line(base, layout, idx, o);
      if constexpr (reduced) {
        Point<float, NJ> pt{};
        for (int k = 0; k + 1 < NJ; ++k) tab_.fill(pt, k, idx[k]);
        for (int i = 0; i < n; ++i) {
          tab_.fill(pt, NJ - 1, i);
          o[i] = std::min(o[i], model_.collision(StoredJoint::to_system(pt)));
        }
      }
    });
    return out;
  }

  const Model& model_;
  const Scenario& sc_;
  ZoneOptions opt_;
  StoredJoint joint_;
  StoredBase base_joint_;
  Grid<NJ> system_grid_;  // the joint model's axis order (results)
  Grid<NJ> grid_;         // storage order (solves)
  Grid<NB> base_grid_;    // storage order: the baseline's solve (its own for a free ego)
  Grid<NE> lifted_grid_;  // the joint grid's ego axes: V_E lifted to the joint nodes
  Grid<NE> ego_grid_;     // the ego solve's grid, lifted_grid_ refined by ego_refinement
  AxisTables<float, NJ> tab_;
  AxisTables<float, NB> base_tab_;
  AxisTables<float, NE> ego_tab_;
  Slab slab_, base_slab_;  // what this rank stores of grid_ and base_grid_ (slab.hpp)
  Slab ego_slab_;          // all of ego_grid_: every rank solves the ego
  BaselineLift<NJ, NB> lift_;
  std::array<std::int64_t, NJ> ego_stride_in_joint_{};
  bool path_ = false;
  std::vector<float> path_lifted_;  // the path constraint's cell minimum on lifted_grid_
  int threads_ = 1;
  std::unique_ptr<EgoSnapshots> ego_;
};

}  // namespace hjzones::detail
