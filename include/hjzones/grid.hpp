// Cartesian grids of rank N = 1..7 with periodic and non-periodic axes.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hjzones {

// One grid axis. A non-periodic axis has nodes at both ends of [lower, upper];
// a periodic axis (an angle) covers one period [lower, upper) without duplicating the end:
//   x(i) = lower + i * h,  h = (upper - lower) / (points - 1)   (non-periodic)
//                          h = (upper - lower) / points         (periodic)
struct Axis {
  std::string name;
  std::string unit;
  double lower = 0.0;
  double upper = 1.0;
  int points = 2;
  bool periodic = false;

  double spacing() const;
  double coordinate(int i) const { return lower + i * spacing(); }
  // Throws std::invalid_argument naming `context` and the violated constraint.
  void validate(const std::string& context) const;
};

// A periodic axis wraps a coordinate at most this many periods from its range; one farther (a
// heading of 1e25 rad) is off the grid: a double that large holds no angle to the grid's
// precision (at 2^20 periods of 2 pi its rounding is 1e-9 rad), and its cell index would
// overflow.
inline constexpr double max_periodic_wraps = 1 << 20;

// Row-major (first axis slowest) index mapping of a grid with points n_0 .. n_{N-1}:
//   flat(i_0, .., i_{N-1}) = sum_k i_k * stride_k,
//   stride_{N-1} = 1,  stride_k = stride_{k+1} * n_{k+1}.
// The last axis is contiguous; solver kernels run their inner loop along it.
template <int N>
class Grid {
  static_assert(N >= 1 && N <= 7, "hjzones grids have rank 1 to 7");

 public:
  static constexpr int rank = N;
  using Index = std::array<int, N>;

  explicit Grid(const std::array<Axis, N>& axes);
  // Throws std::invalid_argument if axes.size() != N.
  explicit Grid(const std::vector<Axis>& axes);

  const Axis& axis(int k) const { return axes_[k]; }
  const std::array<Axis, N>& axes() const { return axes_; }
  std::vector<Axis> axis_list() const { return {axes_.begin(), axes_.end()}; }
  int points(int k) const { return axes_[k].points; }
  double spacing(int k) const { return spacing_[k]; }
  std::int64_t stride(int k) const { return stride_[k]; }
  std::int64_t size() const { return size_; }
  double coordinate(int k, int i) const { return axes_[k].lower + i * spacing_[k]; }

  std::int64_t flat_index(const Index& idx) const {
    std::int64_t f = 0;
    for (int k = 0; k < N; ++k) f += idx[k] * stride_[k];
    return f;
  }
  Index multi_index(std::int64_t flat) const {
    Index idx{};
    for (int k = N - 1; k >= 0; --k) {
      idx[k] = static_cast<int>(flat % axes_[k].points);
      flat /= axes_[k].points;
    }
    return idx;
  }
  // Cell volume (product of spacings); used for volumes of sub-level sets.
  double cell_volume() const;

 private:
  std::array<Axis, N> axes_;
  std::array<double, N> spacing_{};
  std::array<std::int64_t, N> stride_{};
  std::int64_t size_ = 0;
};

// Runtime-rank helpers shared by file I/O and the command line.
std::int64_t point_count(const std::vector<Axis>& axes);
// Whether two axis lists describe the same nodes: names, points, bounds and periodicity (units
// are labels, not compared).
bool same_nodes(const std::vector<Axis>& a, const std::vector<Axis>& b);
// Row-major strides of a runtime-rank grid (the formula above Grid).
std::vector<std::int64_t> row_major_strides(const std::vector<Axis>& axes);
// Rank 1..7, each axis valid (Axis::validate), names unique. Throws std::invalid_argument.
void validate_axes(const std::vector<Axis>& axes, const std::string& context);

// The nodes [begin_k, end_k) of each axis k of a grid: the part of a dataset that one rank of a
// distributed computation holds and writes, row-major over the block:
//   block index of node (i_0, .., i_{N-1}) = sum_k (i_k - begin_k) b_k,
//   b the row-major strides of the extents end_k - begin_k.
// The whole grid is the block of every node (GridBlock::whole).
struct GridBlock {
  std::vector<int> begin, end;

  static GridBlock whole(const std::vector<Axis>& axes);
  // The whole grid but axis `axis`, cut to its nodes [first, last).
  static GridBlock planes(const std::vector<Axis>& axes, int axis, int first, int last);
  bool is_whole(const std::vector<Axis>& axes) const;
  std::int64_t points(const std::vector<Axis>& axes) const;  // nodes in the block
  // The axes with their points cut to the block's extents (for its strides).
  std::vector<Axis> extents(const std::vector<Axis>& axes) const;
  // Throws std::invalid_argument naming `context` unless the block has one range per axis and
  // 0 <= begin_k < end_k <= points of axis k.
  void validate(const std::vector<Axis>& axes, const std::string& context) const;
  bool operator==(const GridBlock&) const = default;
};

}  // namespace hjzones
