#include "hjzones/slab.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace hjzones {

Slab slab_of(int planes, std::int64_t plane_size, int ranks, int rank, int ghost) {
  if (ranks < 1 || rank < 0 || rank >= ranks)
    throw std::invalid_argument(fmt::format("slab_of: rank {} of {} ranks", rank, ranks));
  if (planes < ranks)
    throw std::invalid_argument(fmt::format(
        "the grid's first axis has {} nodes, fewer than the {} ranks: each rank needs at least "
        "one plane (run with at most {} ranks)",
        planes, ranks, planes));
  if (plane_size < 1 || ghost < 0)
    throw std::invalid_argument(
        fmt::format("slab_of: plane_size {} and ghost {} must be positive", plane_size, ghost));
  const int base = planes / ranks, extra = planes % ranks;
  Slab s;
  s.rank = rank;
  s.ranks = ranks;
  s.begin = rank * base + std::min(rank, extra);
  s.end = s.begin + base + (rank < extra ? 1 : 0);
  s.stored_begin = std::max(0, s.begin - ghost);
  s.stored_end = std::min(planes, s.end + ghost);
  s.plane_size = plane_size;
  return s;
}

void check_on_all_ranks(SlabComm* comm, const std::function<void()>& check) {
  if (!comm || comm->ranks() == 1) return check();
  std::string failure;
  bool failed_here = false;
  try {
    check();
  } catch (const std::exception& e) {
    failure = e.what(), failed_here = true;
  }
  std::int64_t failed = failed_here ? 1 : 0;
  comm->sum_all(std::span<std::int64_t>(&failed, 1));
  if (failed_here) throw RanksRefused(failure, true);
  if (failed)
    throw RanksRefused(fmt::format("{} of the {} ranks refused the computation (their messages "
                                   "say why)",
                                   failed, comm->ranks()),
                       false);
}

}  // namespace hjzones
