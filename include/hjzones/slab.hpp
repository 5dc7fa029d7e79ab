// A grid split into slabs of its first (slowest) axis, one per rank of a distributed solve, and
// what such a solve needs from its communicator (without naming MPI; src/distributed/mpi_comm.cpp
// implements it over MPI).
//
// Plane p of a row-major grid (grid.hpp) is the block of flat indices
//   [p * stride_0, (p + 1) * stride_0),
// so a slab of planes is one contiguous block. Rank r owns planes [begin, end); it stores them
// and the g planes on each side that the scheme's stencil reads (its ghost planes, owned by the
// neighbours; fewer at the grid's faces):
//   stored planes [stored_begin, stored_end) = [max(0, begin - g), min(n_0, end + g)),
//   local index of global flat index f = f - stored_begin * stride_0.
// A slab may be thinner than g planes: its ghost planes then come from several ranks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>

namespace hjzones {

struct Slab {
  int rank = 0, ranks = 1;
  int begin = 0, end = 0;                // owned planes
  int stored_begin = 0, stored_end = 0;  // owned and ghost planes
  std::int64_t plane_size = 0;           // stride_0: points per plane

  int owned_planes() const { return end - begin; }
  std::int64_t owned_size() const { return owned_planes() * plane_size; }
  std::int64_t stored_size() const { return (stored_end - stored_begin) * plane_size; }
  // Global flat index of the stored array's first entry.
  std::int64_t origin() const { return stored_begin * plane_size; }
  // Local index of the first owned entry.
  std::int64_t owned_offset() const { return (begin - stored_begin) * plane_size; }
};

// Rank `rank`'s slab of `planes` planes of `plane_size` points split among `ranks` ranks with
// `ghost` ghost planes: the first planes % ranks ranks own one plane more than the others.
// Throws std::invalid_argument when a rank would own no plane (more ranks than planes) or an
// argument is out of range.
Slab slab_of(int planes, std::int64_t plane_size, int ranks, int rank, int ghost);

// The collective operations of a distributed solve. Every rank calls each one in the same order.
class SlabComm {
 public:
  virtual ~SlabComm() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  // Fills the ghost planes of every rank's stored array `values` (entries of `element_bytes`
  // bytes, 4 or 8: float or double) from the ranks that own them; `ghost` as in slab_of.
  void exchange_ghosts(void* values, std::size_t element_bytes, int planes, std::int64_t plane_size,
                       int ghost) {
    start_exchange(values, element_bytes, planes, plane_size, ghost);
    finish_exchange();
  }
  // The exchange in two halves, so that a rank computes while its planes travel. start_exchange
  // posts the messages and returns: until finish_exchange, the owned planes that other ranks
  // store as ghosts (those within `ghost` planes of the slab's ends) must keep their values, and
  // the ghost planes, being written, must not be read. progress_exchange lets the library move
  // the messages along (call it now and then, from the thread that started them: MPI progresses
  // most transfers only inside its calls). One exchange at a time.
  virtual void start_exchange(void* values, std::size_t element_bytes, int planes,
                              std::int64_t plane_size, int ghost) = 0;
  virtual void progress_exchange() = 0;
  virtual void finish_exchange() = 0;
  // Element-wise maximum (sum) over the ranks, in place, the same result on every rank.
  virtual void max_all(std::span<double> values) = 0;
  virtual void sum_all(std::span<std::int64_t> values) = 0;
  // Rank 0 receives every rank's owned planes, in plane order, into `global` (the whole grid's
  // planes * plane_size entries); the other ranks pass nullptr.
  virtual void gather_owned(const void* values, std::size_t element_bytes, int planes,
                            std::int64_t plane_size, int ghost, void* global) = 0;
  // Every rank receives every rank's owned planes, in plane order, into `global`.
  virtual void gather_owned_to_all(const void* values, std::size_t element_bytes, int planes,
                                   std::int64_t plane_size, int ghost, void* global) = 0;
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
