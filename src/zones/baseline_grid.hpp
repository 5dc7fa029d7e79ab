// The maneuver-free baseline on a grid of its own (zone_engine.hpp): the axes of that grid, made
// from the zone's, and the lift of its values onto the zone's nodes. A free ego's heading covers
// the whole circle (the box's psi_E range is a window onto it); a reduced system
// (baseline_model.hpp) has an axis for each of its coordinates, each a combination of joint
// coordinates (the lane frame's y_R = y_C - y_E).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "hjzones/detail/line_box.hpp"
#include "hjzones/grid.hpp"

namespace hjzones::detail {

// Row j of `matrix` (reduced coordinate j = sum_k matrix[j][k] z_k): the joint axis it copies, -1
// if it combines several.
template <std::size_t NJ>
int copied_axis(const std::array<int, NJ>& row) {
  int axis = -1, nonzero = 0;
  for (std::size_t k = 0; k < NJ; ++k)
    if (row[k] != 0) ++nonzero, axis = row[k] == 1 ? int(k) : -1;
  return nonzero == 1 ? axis : -1;
}

// Row `row` as a difference z_plus - z_minus of two joint axes: {plus, minus}; std::logic_error
// for a row that is neither a copy (copied_axis) nor such a difference.
struct DifferenceTerms {
  int plus = -1, minus = -1;
};
template <std::size_t NJ>
DifferenceTerms difference_terms(const std::array<int, NJ>& row) {
  DifferenceTerms d;
  for (std::size_t i = 0; i < NJ; ++i) {
    if (row[i] == 1 && d.plus < 0)
      d.plus = int(i);
    else if (row[i] == -1 && d.minus < 0)
      d.minus = int(i);
    else if (row[i] != 0)
      d.plus = d.minus = -2;
  }
  if (d.plus < 0 || d.minus < 0)
    throw std::logic_error(
        "a reduced coordinate is neither a joint coordinate nor a difference of two");
  return d;
}

// The baseline grid's axes in the solved system's order, from the zone's joint axes `joint`: a
// copied coordinate keeps its joint axis; a difference z_a - z_b spans [lower_a - upper_b,
// upper_a - lower_b] at the finer of the two spacings (its nodes take every difference of the
// zone's nodes within one spacing); with a free ego (heading >= 0: its axis in the solved
// order) that axis covers the whole circle, periodic, at a spacing no coarser than the zone's.
template <std::size_t NB, std::size_t NJ>
std::vector<Axis> baseline_axes(const std::vector<Axis>& joint,
                                const std::array<std::array<int, NJ>, NB>& matrix,
                                const std::array<std::string_view, NB>& names, int heading) {
  std::vector<Axis> out(NB);
  for (std::size_t j = 0; j < NB; ++j) {
    const int k = copied_axis(matrix[j]);
    if (k >= 0) {
      out[j] = joint[std::size_t(k)];
      continue;
    }
    const auto [plus, minus] = difference_terms(matrix[j]);
    const Axis &a = joint[std::size_t(plus)], &b = joint[std::size_t(minus)];
    if (a.periodic || b.periodic)
      throw std::logic_error("baseline_axes: a difference of periodic coordinates");
    Axis& r = out[j];
    r.name = std::string(names[j]), r.unit = a.unit, r.periodic = false;
    r.lower = a.lower - b.upper, r.upper = a.upper - b.lower;  // non-periodic: upper is a node
    const double h = std::min(a.spacing(), b.spacing());
    r.points = std::max(2, int(std::ceil((r.upper - r.lower) / h - 1e-9)) + 1);
  }
  if (heading >= 0) {
    Axis& psi = out[std::size_t(heading)];
    const double two_pi = 2 * std::numbers::pi;
    psi.points = std::max(3, int(std::ceil(two_pi / psi.spacing() - 1e-9)));
    psi.lower = -std::numbers::pi, psi.upper = std::numbers::pi, psi.periodic = true;
  }
  return out;
}

// The lift of values on the baseline's grid onto the zone's nodes: along each axis of the
// baseline's storage order, the node of the zone's axis where that axis copies it with the same
// nodes, else the two nodes around the coordinate and the upper one's weight (periodic axes wrap).
// At most two axes interpolate (the free heading and the lane frame's y_R); the contiguous axis
// must be the zone's, node for node.
template <int NJ, int NB>
class BaselineLift {
 public:
  // zone, base: the grids in storage order; zone_order[k], base_order[k]: the system axis of
  // storage axis k; matrix: the reduction, in the systems' orders.
  BaselineLift(const Grid<NJ>& zone, const std::array<int, NJ>& zone_order, const Grid<NB>& base,
               const std::array<int, NB>& base_order,
               const std::array<std::array<int, NJ>, NB>& matrix)
      : zone_(zone), base_(base) {
    std::array<int, NJ> zone_position{};
    for (int k = 0; k < NJ; ++k) zone_position[zone_order[k]] = k;
    for (int b = 0; b < NB; ++b) {
      const std::array<int, NJ>& row = matrix[base_order[b]];
      const int k = copied_axis(row);
      Rule& r = rules_[b];
      if (k >= 0 && same_nodes({zone.axis(zone_position[k])}, {base.axis(b)})) {
        r.copy_from = zone_position[k];
      } else {
        for (int i = 0; i < NJ; ++i) r.weights[zone_position[i]] = row[i];
        ++interpolating_;
      }
    }
    if (rules_[NB - 1].copy_from != NJ - 1 || interpolating_ > 2)
      throw std::logic_error("BaselineLift: the baseline's grid lines are not the zone's");
  }

  // Whether storage axis a of the baseline copies the zone's axis a: then a rank's slab of the
  // baseline, cut alike, holds the nodes of that axis its zone slab needs (no gather).
  bool axis_copied(int a) const { return a + 1 < NB && rules_[std::size_t(a)].copy_from == a; }

  // The lifted values of one zone grid line (global indices `idx` of axes 0..NJ-2) into `o`;
  // `base` holds the baseline grid's values as `layout` stores them (all of them, or a slab's).
  void lift_line(std::span<const float> base, const LineBox<NB>& layout,
                 const std::array<int, NJ>& idx, float* o) const {
    const int n = zone_.points(NJ - 1);
    std::int64_t offset = 0;
    std::array<std::int64_t, 2> up{};
    std::array<float, 2> w{};
    int m = 0;
    for (int b = 0; b + 1 < NB; ++b) {
      const Rule& r = rules_[b];
      if (r.copy_from >= 0) {
        offset += (idx[r.copy_from] - layout.stored_lo[b]) * layout.stride[b];
        continue;
      }
      const Axis& a = base_.axis(b);
      double c = 0;
      for (int k = 0; k + 1 < NJ; ++k)
        if (r.weights[k] != 0) c += r.weights[k] * zone_.axis(k).coordinate(idx[k]);
      const double t = (c - a.lower) / a.spacing();
      int below = 0, above = 0;
      if (a.periodic) {
        const double fl = std::floor(t);
        below = int(((std::int64_t(fl) % a.points) + a.points) % a.points);
        above = (below + 1) % a.points;
        w[m] = float(t - fl);
      } else {
        const double tc = std::clamp(t, 0.0, double(a.points - 1));
        below = std::min(int(std::floor(tc)), a.points - 2), above = below + 1;
        w[m] = float(tc - below);
      }
      offset += (below - layout.stored_lo[b]) * layout.stride[b];
      up[m++] = (above - below) * layout.stride[b];
    }
    const float* v = base.data() + offset;
    if (m == 0) {
      for (int i = 0; i < n; ++i) o[i] = v[i];
    } else if (m == 1) {
      const float* hi = v + up[0];
      for (int i = 0; i < n; ++i) o[i] = (1 - w[0]) * v[i] + w[0] * hi[i];
    } else {
      const float *v10 = v + up[0], *v01 = v + up[1], *v11 = v + up[0] + up[1];
      for (int i = 0; i < n; ++i)
        o[i] = (1 - w[1]) * ((1 - w[0]) * v[i] + w[0] * v10[i]) +
               w[1] * ((1 - w[0]) * v01[i] + w[0] * v11[i]);
    }
  }

 private:
  // How storage axis b of the baseline is found from a zone node: copied from zone storage axis
  // copy_from, or interpolated at the coordinate sum_k weights[k] x_k (k zone storage axes).
  struct Rule {
    int copy_from = -1;
    std::array<int, NJ> weights{};
  };
  const Grid<NJ>& zone_;
  const Grid<NB>& base_;
  std::array<Rule, NB> rules_{};
  int interpolating_ = 0;
};

}  // namespace hjzones::detail
