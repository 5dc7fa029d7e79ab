// Multilinear interpolation of values on a grid of rank 1 to 7 (value-file layout, row-major):
// the one interpolator of the readers (Zone and through it the queries, scenes and verification;
// slices for pictures). At coordinates z, one per axis,
//   V(z) = sum over the 2^N corners c of the cell holding z of  prod_k w_k(c_k) * V[c],
//   t_k = (z_k - lower_k) / h_k,  i_k = floor(t_k),
//   w_k(i_k + 1) = t_k - i_k,  w_k(i_k) = 1 - (t_k - i_k),
// exact for multilinear functions of the nodes' values, evaluated one axis at a time (a + w (b -
// a)). A periodic axis wraps, within max_periodic_wraps periods of its range (grid.hpp); on a
// non-periodic axis a coordinate outside [lower, upper] is off the grid: the value is NaN, never
// clamped to an answer. interpolate() (interpolate.hpp) is its slow reference.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hjzones/grid.hpp"
#include "hjzones/interpolate.hpp"

namespace hjzones {

class GridInterpolator {
 public:
  // Throws std::invalid_argument for a rank outside 1..7 or an invalid axis (validate_axes),
  // the message starting with `context`.
  explicit GridInterpolator(const std::vector<Axis>& axes,
                            const std::string& context = "interpolation");

  const std::vector<Axis>& axes() const { return axes_; }
  int rank() const { return int(axes_.size()); }
  std::int64_t points() const { return points_; }

  // V at one state (rank() coordinates) from `values` (points() of them), NaN off the grid.
  // Throws std::invalid_argument for a state or an array of another size.
  double value(std::span<const float> values, std::span<const double> state) const;
  // The same, for a state that must lie on the grid: std::out_of_range naming the first axis
  // off it.
  double value_on_grid(std::span<const float> values, std::span<const double> state) const;
  // The first axis whose coordinate is off the grid (or not finite), -1 if the state is on it.
  int off_grid_axis(std::span<const double> state) const;

  // A batch: `states` row-major, n x rank(), out n values. `threads` 0: all cores; the values do
  // not depend on it. From 4,096 states on they are answered in the order of their cells (faster
  // over a large grid; each value equals the single query's).
  void value(std::span<const float> values, std::span<const double> states, std::span<double> out,
             int threads = 0) const;

  // The 2D slice through the nodes of axes `ax` and `ay`, the other axes at `at[k]` (rank()
  // coordinates; at[ax] and at[ay] ignored), each value as value() gives it. Throws
  // std::invalid_argument for two equal or missing axes, std::out_of_range naming a fixed axis
  // off the grid.
  Slice2D slice(std::span<const float> values, int ax, int ay, const std::vector<double>& at) const;

 private:
  // Per axis, what a query needs: t = (z - lower) * inverse_spacing.
  struct AxisLookup {
    double lower = 0, inverse_spacing = 1, last = 1;  // last: points - 1
    std::int64_t stride = 1;
    int points = 2;
    bool periodic = false;
  };
  template <int N>
  static bool locate(const AxisLookup* axes, const double* state, std::int64_t& base,
                     std::int64_t* up, double* w);
  template <int N>
  static double lookup_rank(const AxisLookup* axes, const float* data, const double* state);
  template <int N>
  static void batch_rank(const AxisLookup* axes, const float* data, const double* states,
                         double* out, std::int64_t n, int threads);
  template <class F>
  decltype(auto) with_rank(F&& f) const;
  void check_values(std::span<const float> values) const;
  double lookup(const float* data, const double* state) const;

  std::vector<Axis> axes_;
  std::vector<AxisLookup> lookup_;
  std::int64_t points_ = 0;
};

}  // namespace hjzones
