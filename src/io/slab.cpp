#include "hjzones/slab.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace hjzones {

namespace {

// Node range [begin, end) of part `part` of `parts` of an axis of n nodes, and its stored range.
void cut(int n, int parts, int part, int ghost, int& begin, int& end, int& stored_begin,
         int& stored_end) {
  const int base = n / parts, extra = n % parts;
  begin = part * base + std::min(part, extra);
  end = begin + base + (part < extra ? 1 : 0);
  stored_begin = std::max(0, begin - ghost);
  stored_end = std::min(n, end + ghost);
}

}  // namespace

Slab slab_of(const SlabShape& shape, int ranks, int rank) {
  if (ranks < 1 || rank < 0 || rank >= ranks)
    throw std::invalid_argument(fmt::format("slab_of: rank {} of {} ranks", rank, ranks));
  if (shape.planes < 1 || shape.rows < 1 || shape.row_size < 1 || shape.ghost < 0)
    throw std::invalid_argument(
        fmt::format("slab_of: planes {}, rows {} and row_size {} must be positive, ghost {} not "
                    "negative",
                    shape.planes, shape.rows, shape.row_size, shape.ghost));
  int p0 = std::min(ranks, shape.planes);
  while (ranks % p0 != 0) --p0;
  if (ranks / p0 > shape.rows) {
    std::string fits;
    for (int k = 1; k <= 64 && k <= shape.planes * shape.rows; ++k) {
      int d = std::min(k, shape.planes);
      while (k % d != 0) --d;
      if (k / d <= shape.rows) fits += (fits.empty() ? "" : ", ") + std::to_string(k);
    }
    throw std::invalid_argument(fmt::format(
        "the grid's first two axes have {} x {} nodes; {} ranks would leave a rank without a "
        "node: the first axis is cut into at most {} ranges and {} ranks need {} ranges of the "
        "second (run with one of {}{} ranks)",
        shape.planes, shape.rows, ranks, shape.planes, ranks, ranks / p0, fits,
        shape.planes * shape.rows > 64 ? ", ..." : ""));
  }
  Slab s;
  s.rank = rank;
  s.ranks = ranks;
  s.split = {p0, ranks / p0};
  s.row_size = shape.row_size;
  cut(shape.planes, p0, rank / s.split[1], shape.ghost, s.begin[0], s.end[0], s.stored_begin[0],
      s.stored_end[0]);
  cut(shape.rows, s.split[1], rank % s.split[1], shape.ghost, s.begin[1], s.end[1],
      s.stored_begin[1], s.stored_end[1]);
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
