#include "hjzones/zones.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include <fmt/format.h>

#include "hjzones/resources.hpp"
#include "hjzones/world.hpp"
#include "zone_engine.hpp"

namespace hjzones {

std::string_view to_string(ConvolutionMethod m) {
  return m == ConvolutionMethod::Fused ? "fused" : "sweep";
}

ConvolutionMethod parse_method(std::string_view s) {
  if (s == "fused") return ConvolutionMethod::Fused;
  if (s == "sweep") return ConvolutionMethod::Sweep;
  throw std::invalid_argument(fmt::format("method '{}' is not one of fused|sweep", s));
}

namespace {
constexpr double mib = 1048576.0;
// The arrays on top of what the process holds already (libraries, the scenario).
double planned_peak(const ZonePlan& p) {
  return p.peak_bytes + double(peak_resident_bytes());
}
// What the machine's memory must hold: this process's planned peak, or its ranks' together.
double machine_peak(const ZonePlan& p) {
  return p.machine_ranks > 1 ? p.machine_peak_bytes : planned_peak(p);
}
}  // namespace

void ZoneOptions::validate() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument("zone options: " + m); };
  if (joint_max_steps < 0) fail(fmt::format("joint_max_steps = {} must be >= 0", joint_max_steps));
  if (!(checkpoint_every_seconds >= 0))
    fail(fmt::format("checkpoint_every_seconds = {} must be >= 0", checkpoint_every_seconds));
  if (!(memory_per_rank_bytes >= 0 && std::isfinite(memory_per_rank_bytes)))
    fail(fmt::format("memory_per_rank_bytes = {} must be a finite number >= 0",
                     memory_per_rank_bytes));
}

void check_zone_plan(const ZonePlan& p, const Scenario& s, const ZoneOptions& o) {
  check_fits_in_memory(p.peak_bytes, fmt::format("the zone computation on {} joint and {} ego "
                                                 "grid points",
                                                 p.joint_points, p.ego_points));
  if (p.machine_ranks > 1 && !(p.machine_peak_bytes <= double(physical_memory_bytes())))
    throw std::invalid_argument(fmt::format(
        "the zone computation on {} joint grid points needs {:.1f} MiB on the {} ranks that share "
        "this machine together, more than its {:.1f} MiB; run fewer ranks on each machine (more "
        "machines, or more threads per rank)",
        p.joint_points, p.machine_peak_bytes / mib, p.machine_ranks,
        double(physical_memory_bytes()) / mib));
  if (o.memory_per_rank_bytes > 0 && planned_peak(p) > o.memory_per_rank_bytes)
    throw std::invalid_argument(fmt::format(
        "the zone computation on {} joint grid points needs {:.1f} MiB {}, more than the limit of "
        "{:.1f} MiB per rank (--memory-per-rank); run it on more ranks (mpirun -np K) or raise "
        "the limit",
        p.joint_points, planned_peak(p) / mib,
        p.ranks > 1 ? fmt::format("on this rank of {}", p.ranks) : std::string("in one process"),
        o.memory_per_rank_bytes / mib));
  const double limit = s.solver.step_limit;
  auto check = [&](double steps, double dt, const char* what) {
    if (!(steps <= limit))
      throw std::invalid_argument(fmt::format(
          "the {} needs about {:.3g} steps (CFL step dt = {:.3g} s), more than step_limit = "
          "{:.0f}; check the horizon, speed, steering and cfl values, or raise the limit "
          "(--step-limit, or solver.step_limit in the scenario)",
          what, steps, dt, limit));
  };
  check(p.ego_steps, p.ego_dt, "ego maneuver solve");
  check(p.zone_steps, p.joint_dt,
        o.method == ConvolutionMethod::Fused ? "zone solve" : "sweep's K solves");
  check(p.baseline_steps, p.joint_dt, "baseline solve");
}

namespace {

template <class F>
auto with_engine(const Scenario& scenario, const ZoneOptions& options, F&& f) {
  scenario.validate();
  options.validate();
  // Before the engine's per-axis tables: a zone holds at least two joint-grid arrays.
  double points = 1;
  for (const Axis& a : scenario.axes) points *= a.points;
  // A distributed computation holds about its share on each rank (the plan checks it exactly).
  check_on_all_ranks(options.comm, [&] {
    check_fits_in_memory(8 * points / (options.comm ? options.comm->ranks() : 1),
                         fmt::format("the zone computation on {:.4g} grid points", points));
  });
  return std::visit(
      [&](const auto& maneuver) {
        const auto model =
            maneuver.model(scenario.ego, scenario.contender, scenario.zone_collision_radius());
        detail::ZoneEngine<std::decay_t<decltype(model)>> engine(model, scenario, options);
        return f(engine);
      },
      scenario.maneuver);
}

}  // namespace

namespace {

// The engine's plan with the machine's figures: every rank's planned peak summed over the ranks
// that share its machine (collective; nothing here throws, so no rank leaves the others waiting).
template <class Engine>
ZonePlan machine_plan(const Engine& engine, SlabComm* comm) {
  ZonePlan p = engine.plan();
  if (comm && comm->ranks() > 1) {
    double peak = planned_peak(p);
    comm->sum_on_machine(std::span<double>(&peak, 1));
    p.machine_ranks = comm->ranks_on_machine();
    p.machine_peak_bytes = peak;
  }
  return p;
}

}  // namespace

ZonePlan plan_zone(const Scenario& scenario, const ZoneOptions& options) {
  return with_engine(scenario, options,
                     [&](const auto& engine) { return machine_plan(engine, options.comm); });
}

ZoneValues compute_zone(const Scenario& scenario, const ZoneOptions& options) {
  return with_engine(scenario, options, [&](auto& engine) {
    const ZonePlan plan = machine_plan(engine, options.comm);
    check_on_all_ranks(options.comm, [&] { check_zone_plan(plan, scenario, options); });
    ZoneValues z = engine.run();
    if (z.summary.reason == StopReason::ReachedHorizon && !z.zone.empty())
      lower_values(scenario, z, scenario.zone_margin(), scenario.baseline_margin());
    return z;
  });
}

std::string ZonePlan::report() const {
  std::string steps = fmt::format("ego {:.0f}, zone {:.0f}", ego_steps, zone_steps);
  if (baseline_steps > 0) steps += fmt::format(", baseline {:.0f}", baseline_steps);
  return fmt::format(
      "plan: {} steps (joint dt {:.4g} s); peak memory at most {:.1f} MiB{}{} of {:.0f} MiB "
      "available",
      steps, joint_dt, planned_peak(*this) / mib,
      ranks > 1 ? fmt::format(" per rank of {} ({})", ranks, split) : "",
      machine_ranks > 1 ? fmt::format(", {:.1f} MiB for the {} on this machine",
                                      machine_peak_bytes / mib, machine_ranks)
                        : "",
      double(available_memory_bytes()) / mib);
}

bool ZonePlan::exceeds_available_memory() const {
  return machine_peak(*this) > double(available_memory_bytes());
}

std::string ZoneSummary::report() const {
  std::string s =
      fmt::format("ego value: {} steps, {:.2f} s; zone: {} solve(s), {} steps, {:.2f} s", ego.steps,
                  ego.wall_seconds, zone_solves, zone.steps, zone.wall_seconds);
  if (baseline.steps > 0)
    s += fmt::format("; baseline: {} steps, {:.2f} s", baseline.steps, baseline.wall_seconds);
  return s + fmt::format("\ntotal {:.2f} s, peak memory {:.1f} MiB", wall_seconds,
                         double(peak_resident_bytes()) / mib);
}

namespace {

// Calls f(model, rank) with the maneuver's model colliding at the scenario's collision radius (no
// buffer, no cell margin): the radius the clearance is measured from.
template <class F>
decltype(auto) with_clearance_model(const Scenario& s, F&& f) {
  return std::visit(
      [&](const auto& maneuver) {
        return f(maneuver.model(s.ego, s.contender, s.collision_radius),
                 std::integral_constant<int, int(std::decay_t<decltype(maneuver)>::axes.size())>{});
      },
      s.maneuver);
}

// values[i] += sign * m(z_i) over the block's nodes, the clearance from per-axis sin/cos tables
// (the models take a point with both) so that no node costs a trigonometric call.
void shift_by_margin(const Scenario& s, std::span<float> values, const ValueMargin& m, int sign,
                     const std::optional<GridBlock>& block) {
  const std::vector<Axis>& axes = s.axes;
  const GridBlock b = block ? *block : GridBlock::whole(axes);
  b.validate(axes, "a value margin's block");
  const std::int64_t points = b.points(axes);
  if (std::int64_t(values.size()) != points)
    throw std::invalid_argument(
        fmt::format("a value margin for {} grid points applied to a dataset of {} values", points,
                    values.size()));
  if (m.per_clearance == 0) {
    if (m.uniform != 0)
      for (float& v : values) v = float(double(v) + sign * m.uniform);
    return;
  }
  with_clearance_model(s, [&](const auto& model, auto rank) {
    constexpr int N = decltype(rank)::value;
    std::array<std::vector<double>, N> x, sn, cs;
    for (int k = 0; k < N; ++k)
      for (int i = 0; i < axes[std::size_t(k)].points; ++i) {
        const double c = axes[std::size_t(k)].coordinate(i);
        x[std::size_t(k)].push_back(c), sn[std::size_t(k)].push_back(std::sin(c)),
            cs[std::size_t(k)].push_back(std::cos(c));
      }
    // The block's nodes: first[k] + node[k], node[k] in [0, count[k]).
    std::array<int, N> first{}, count{};
    for (std::size_t k = 0; k < std::size_t(N); ++k)
      first[k] = b.begin[k], count[k] = b.end[k] - b.begin[k];
    const std::int64_t outer = count[0], inner = points / outer;
#pragma omp parallel for schedule(static)
    for (std::int64_t o = 0; o < outer; ++o) {
      std::array<int, N> node{};
      node[0] = int(o);
      Point<double, N> p;
      for (std::int64_t j = 0; j < inner; ++j) {
        for (int k = 0; k < N; ++k) {
          const auto i = std::size_t(first[std::size_t(k)] + node[std::size_t(k)]);
          p.x[std::size_t(k)] = x[std::size_t(k)][i], p.sin[std::size_t(k)] = sn[std::size_t(k)][i],
          p.cos[std::size_t(k)] = cs[std::size_t(k)][i];
        }
        const double c = std::max(0.0, double(model.collision(p)));
        float& v = values[std::size_t(o * inner + j)];
        v = float(double(v) + sign * m.at(c));
        for (int k = N - 1; k > 0 && ++node[std::size_t(k)] == count[std::size_t(k)]; --k)
          node[std::size_t(k)] = 0;
      }
    }
  });
}

}  // namespace

double clearance(const Scenario& s, std::span<const double> state) {
  return with_clearance_model(s, [&](const auto& model, auto rank) {
    constexpr int N = decltype(rank)::value;
    if (state.size() != std::size_t(N))
      throw std::invalid_argument(
          fmt::format("clearance: a state of the {} zone has {} "
                      "coordinates, got {}",
                      maneuver_name(s.maneuver), N, state.size()));
    std::array<double, N> z;
    std::copy(state.begin(), state.end(), z.begin());
    return std::max(0.0, double(model.collision(trig_point<N>(z))));
  });
}

double largest_clearance(const Scenario& s) {
  const std::size_t n = s.axes.size();
  double largest = 0;
  std::vector<double> corner(n);
  for (std::uint32_t bits = 0; bits < (1u << n); ++bits) {
    for (std::size_t k = 0; k < n; ++k) {
      const Axis& a = s.axes[k];
      corner[k] = (bits >> k) & 1u ? a.coordinate(a.points - 1) : a.lower;
    }
    largest = std::max(largest, clearance(s, corner));
  }
  return largest;
}

void lower_by_margin(const Scenario& s, std::span<float> values, const ValueMargin& m,
                     const std::optional<GridBlock>& block) {
  shift_by_margin(s, values, m, -1, block);
}

void raise_by_margin(const Scenario& s, std::span<float> values, const ValueMargin& m,
                     const std::optional<GridBlock>& block) {
  shift_by_margin(s, values, m, +1, block);
}

void lower_values(const Scenario& s, ZoneValues& values, const ValueMargin& zone,
                  const ValueMargin& baseline) {
  lower_by_margin(s, values.zone, zone, values.block);
  if (!values.baseline.empty()) lower_by_margin(s, values.baseline, baseline, values.block);
}

double zone_fraction(std::span<const float> v) {
  std::int64_t inside = 0;
  for (float x : v) inside += x <= 0;
  return v.empty() ? 0.0 : double(inside) / double(v.size());
}

double start_slice_fraction(const std::vector<Axis>& axes, std::span<const float> v,
                            const std::vector<int>& fixed) {
  const std::vector<std::int64_t> stride = row_major_strides(axes);
  const int m = int(fixed.size());
  std::int64_t base_offset = 0;
  std::vector<double> weight(std::size_t(1) << m, 1.0);
  std::vector<std::int64_t> corner(std::size_t(1) << m, 0);
  for (int j = 0; j < m; ++j) {
    const Axis& a = axes[std::size_t(fixed[j])];
    const double t = (0.0 - a.lower) / a.spacing();
    if (!(t >= 0 && t <= a.points - 1)) return std::numeric_limits<double>::quiet_NaN();
    const int i = std::min(int(t), a.points - 2);
    const double w = t - i;
    base_offset += i * stride[std::size_t(fixed[j])];
    for (std::size_t c = 0; c < weight.size(); ++c) {
      const bool upper = (c >> j) & 1;
      weight[c] *= upper ? w : 1 - w;
      corner[c] += upper ? stride[std::size_t(fixed[j])] : 0;
    }
  }
  std::int64_t inside = 0, nodes = 0;
  for (std::int64_t f = 0; f < std::int64_t(v.size()); ++f) {
    bool on_slice = true;  // the slice's nodes: index 0 on every fixed axis
    for (int k : fixed)
      on_slice = on_slice && (f / stride[std::size_t(k)]) % axes[std::size_t(k)].points == 0;
    if (!on_slice) continue;
    double value = 0;
    for (std::size_t c = 0; c < weight.size(); ++c)
      value += weight[c] * v[std::size_t(f + base_offset + corner[c])];
    inside += value <= 0;
    ++nodes;
  }
  return nodes ? double(inside) / double(nodes) : 0.0;
}

std::vector<BoundaryContact> boundary_contacts(const std::vector<Axis>& axes,
                                               std::span<const float> values,
                                               const std::vector<std::string>& physical,
                                               const std::vector<GridFace>& closed,
                                               const std::optional<GridBlock>& block,
                                               const std::vector<DifferenceAxis>& differences) {
  const GridBlock b = block ? *block : GridBlock::whole(axes);
  b.validate(axes, "boundary contacts");
  if (std::int64_t(values.size()) != b.points(axes))
    throw std::invalid_argument(fmt::format("boundary contacts: {} values on a block of {} nodes",
                                            values.size(), b.points(axes)));
  const std::vector<Axis> block_axes = b.extents(axes);  // for the block's points and strides
  const std::vector<std::int64_t> stride = row_major_strides(block_axes);
  std::vector<BoundaryContact> out;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (axes[k].periodic ||
        std::find(physical.begin(), physical.end(), axes[k].name) != physical.end())
      continue;
    std::int64_t lo = 0, hi = 0;
    const int first = b.begin[k];
    for (std::size_t f = 0; f < values.size(); ++f) {
      const std::int64_t i = first + std::int64_t(f) / stride[k] % block_axes[k].points;
      if (values[f] > 0) continue;
      lo += i == 0;
      hi += i == axes[k].points - 1;
    }
    auto open = [&](bool upper) {
      return std::find(closed.begin(), closed.end(), GridFace{axes[k].name, upper}) == closed.end();
    };
    if (lo && open(false)) out.push_back({axes[k].name, false, lo});
    if (hi && open(true)) out.push_back({axes[k].name, true, hi});
  }
  auto index_of = [&](const std::string& name) {
    for (std::size_t k = 0; k < axes.size(); ++k)
      if (axes[k].name == name) return k;
    throw std::invalid_argument(fmt::format("boundary contacts: no axis named '{}'", name));
  };
  for (const DifferenceAxis& d : differences) {
    const std::size_t p = index_of(d.plus), m = index_of(d.minus);
    const int first_p = b.begin[p], first_m = b.begin[m];
    const int last_p = axes[p].points - 1, last_m = axes[m].points - 1;
    std::int64_t lo = 0, hi = 0;
    for (std::size_t f = 0; f < values.size(); ++f) {
      if (values[f] > 0) continue;
      const std::int64_t ip = first_p + std::int64_t(f) / stride[p] % block_axes[p].points;
      const std::int64_t im = first_m + std::int64_t(f) / stride[m] % block_axes[m].points;
      lo += ip == 0 && im == last_m;
      hi += ip == last_p && im == 0;
    }
    if (lo) out.push_back({d.name, false, lo});
    if (hi) out.push_back({d.name, true, hi});
  }
  return out;
}

std::vector<GridFace> closed_faces(const Scenario& scenario) {
  return std::visit(
      [&](const auto& maneuver) {
        std::vector<GridFace> out;
        const auto model =
            maneuver.model(scenario.ego, scenario.contender, scenario.zone_collision_radius());
        using Joint = decltype(model.joint);
        constexpr std::size_t NE = Joint::ego_axes.size();
        if constexpr (requires(const std::array<double, NE>& e) {
                        model.path_constraint(trig_point<int(NE)>(e));
                      }) {
          if (!model.path_constrained()) return out;
          // The constraint is checked just beyond the face, the other ego axes at their
          // middle: exact for a constraint on one axis, as the shipped ones are.
          std::array<double, NE> middle{};
          for (std::size_t j = 0; j < NE; ++j) {
            const Axis& a = scenario.axes[std::size_t(Joint::ego_axes[j])];
            middle[j] = (a.lower + a.upper) / 2;
          }
          for (std::size_t j = 0; j < NE; ++j) {
            const Axis& a = scenario.axes[std::size_t(Joint::ego_axes[j])];
            const double upper = a.coordinate(a.points - 1), nudge = 1e-6 * a.spacing();
            for (const bool up : {false, true}) {
              std::array<double, NE> e = middle;
              e[j] = up ? upper + nudge : a.lower - nudge;
              if (model.path_constraint(trig_point<int(NE)>(e)) > 0) out.push_back({a.name, up});
            }
          }
        }
        return out;
      },
      scenario.maneuver);
}

std::vector<GridFace> baseline_closed_faces(const Scenario& scenario) {
  return std::visit(
      [&](const auto& maneuver) {
        using Model = decltype(maneuver.model(scenario.ego, scenario.contender, 1.0));
        using Base = detail::BaselineModel<Model>;
        std::vector<GridFace> out;
        if constexpr (Base::free) {
          const std::string& psi = scenario.axes[Base::type::ego_heading_axis].name;
          out = {{psi, false}, {psi, true}};
        }
        for (const DifferenceAxis& d : baseline_difference_axes(scenario))
          for (const std::string* axis : {&d.plus, &d.minus})
            for (const bool upper : {false, true})
              if (std::find(out.begin(), out.end(), GridFace{*axis, upper}) == out.end())
                out.push_back({*axis, upper});
        return out;
      },
      scenario.maneuver);
}

std::vector<DifferenceAxis> baseline_difference_axes(const Scenario& scenario) {
  return std::visit(
      [&](const auto& maneuver) {
        using Model = decltype(maneuver.model(scenario.ego, scenario.contender, 1.0));
        using Joint = typename detail::BaselineModel<Model>::type;
        using R = detail::Reduction<Joint>;
        std::vector<DifferenceAxis> out;
        for (std::size_t j = 0; j < R::matrix.size(); ++j) {
          const auto& row = R::matrix[j];
          if (detail::copied_axis(row) >= 0) continue;
          const detail::DifferenceTerms t = detail::difference_terms(row);
          out.push_back({std::string(R::type::axis_names[j]),
                         scenario.axes[std::size_t(t.plus)].name,
                         scenario.axes[std::size_t(t.minus)].name});
        }
        return out;
      },
      scenario.maneuver);
}

}  // namespace hjzones
