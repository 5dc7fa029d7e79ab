// A grid split into slabs, one per rank of a distributed solve, and what such a solve needs from
// its communicator (without naming MPI; src/distributed/mpi_comm.cpp implements it over MPI).
//
// The grid's first two axes are cut into ranges: the ranks form a grid of P_0 x P_1 (rank
// r = r_0 P_1 + r_1), rank r owns nodes [begin_a, end_a) of axis a = 0, 1 and all of the others
// (a slab of planes when P_1 = 1, else a pencil). P_0 x P_1 is the factorisation of the ranks
// whose largest rank stores the fewest nodes (ghosts included), cutting no periodic axis. It stores
// them and the g nodes on each side along each cut axis that the scheme's stencil reads (its
// ghosts, owned by the neighbours; fewer at the grid's faces):
//   stored nodes [stored_begin_a, stored_end_a) = [max(0, begin_a - g), min(n_a, end_a + g)),
// row-major with the cut extents (a row is the row_size = stride_1 points of one node of axis 1):
//   local index of node (i_0, i_1, rest) = ((i_0 - stored_begin_0) m_1 + i_1 - stored_begin_1)
//       * row_size + rest,   m_1 = stored_end_1 - stored_begin_1,
// which with P_1 = 1 is the global flat index less stored_begin_0 * stride_0. The stencil is one
// axis at a time, so the corners (ghost along both cut axes) are stored but never exchanged nor
// read. A slab may be thinner than g nodes: its ghosts then come from several ranks.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>

namespace hjzones {

// What a split needs of a grid: the nodes of its first two axes (rows = 1 for a grid of rank 1 or
// whose second axis is its contiguous one, which is never cut), the points per node of axis 1,
// the ghost width, and which of the two axes are periodic (never cut: their ghosts would wrap
// around to another rank's far face).
struct SlabShape {
  int planes = 1, rows = 1;
  std::int64_t row_size = 1;
  int ghost = 0;
  std::array<bool, 2> periodic{false, false};
};

struct Slab {
  int rank = 0, ranks = 1;
  std::array<int, 2> split{1, 1};                   // P_0, P_1
  std::array<int, 2> begin{}, end{};                // owned nodes of axes 0 and 1
  std::array<int, 2> stored_begin{}, stored_end{};  // owned and ghost nodes
  std::int64_t row_size = 0;                        // points per node of axis 1

  int owned(int a) const { return end[a] - begin[a]; }
  int stored(int a) const { return stored_end[a] - stored_begin[a]; }
  // Local stride of axis 0: the stored points of one plane.
  std::int64_t plane_stride() const { return stored(1) * row_size; }
  std::int64_t owned_size() const { return std::int64_t(owned(0)) * owned(1) * row_size; }
  std::int64_t stored_size() const { return std::int64_t(stored(0)) * plane_stride(); }
  // Local index of the first point of node (i0, i1) (both stored).
  std::int64_t local(int i0, int i1) const {
    return (std::int64_t(i0 - stored_begin[0]) * stored(1) + (i1 - stored_begin[1])) * row_size;
  }
  // The owned points are owned(0) runs of owned(1) * row_size contiguous ones: run p (of plane
  // begin[0] + p) starts at local index owned_run(p).
  std::int64_t owned_run(int p) const { return local(begin[0] + p, begin[1]); }
  std::int64_t owned_run_size() const { return std::int64_t(owned(1)) * row_size; }
};

// Rank `rank`'s slab of `shape` split among `ranks` ranks: among the P_0 x P_1 = ranks with
// P_a at most axis a's nodes (1 for a periodic axis), the one whose largest rank stores the
// fewest nodes, the larger P_0 among equals (fewer strided faces); along each cut axis the first
// n % P ranges hold one node more than the others. Throws std::invalid_argument, with the rank
// counts that fit, when no such split exists (a rank would own no node) or an argument is out of
// range.
Slab slab_of(const SlabShape& shape, int ranks, int rank);

// The collective operations of a distributed solve. Every rank calls each one in the same order.
class SlabComm {
 public:
  virtual ~SlabComm() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  // Fills the ghosts of every rank's stored array `values` (entries of `element_bytes` bytes, 4
  // or 8: float or double; the slab of `shape`) from the ranks that own them.
  void exchange_ghosts(void* values, std::size_t element_bytes, const SlabShape& shape) {
    start_exchange(values, element_bytes, shape);
    finish_exchange();
  }
  // The exchange in two halves, so that a rank computes while its ghosts travel. start_exchange
  // posts the messages and returns: until finish_exchange, the owned nodes that other ranks
  // store as ghosts (those within `ghost` nodes of the slab's faces) must keep their values, and
  // the ghosts, being written, must not be read. progress_exchange lets the library move
  // the messages along (call it now and then, from the thread that started them: MPI progresses
  // most transfers only inside its calls). One exchange at a time.
  virtual void start_exchange(void* values, std::size_t element_bytes, const SlabShape& shape) = 0;
  virtual void progress_exchange() = 0;
  virtual void finish_exchange() = 0;
  // Element-wise maximum (sum) over the ranks, in place, the same result on every rank.
  virtual void max_all(std::span<double> values) = 0;
  virtual void sum_all(std::span<std::int64_t> values) = 0;
  // Element-wise sum over the ranks that share this rank's machine (its memory), in place; the
  // number of those ranks, this one included.
  virtual void sum_on_machine(std::span<double> values) = 0;
  virtual int ranks_on_machine() const = 0;
  // Rank 0 receives every rank's owned nodes into `global`, the whole grid's planes * rows *
  // row_size entries, row-major; the other ranks pass nullptr.
  virtual void gather_owned(const void* values, std::size_t element_bytes, const SlabShape& shape,
                            void* global) = 0;
  // Every rank receives every rank's owned nodes into `global`.
  virtual void gather_owned_to_all(const void* values, std::size_t element_bytes,
                                   const SlabShape& shape, void* global) = 0;
};

// Whether this process reports and writes the files: one process (no `comm`), or rank 0.
inline bool reporting_rank(const SlabComm* comm) {
  return !comm || comm->rank() == 0;
}

// What every rank of a distributed computation throws when a check failed on one or more of them
// (check_on_all_ranks): `here` on the ranks where it failed (what() is their own message), else
// what() counts the ranks that refused.
class RanksRefused : public std::runtime_error {
 public:
  RanksRefused(const std::string& what, bool here) : std::runtime_error(what), here_(here) {}
  bool here() const { return here_; }

 private:
  bool here_;
};

// Runs `check` on every rank of `comm` and, if it threw on any, throws RanksRefused on all of them,
// so that no rank goes on into a collective operation that the others have left. Without
// `comm`, or with one rank, it just runs `check` (its exceptions unchanged).
void check_on_all_ranks(SlabComm* comm, const std::function<void()>& check);

}  // namespace hjzones
