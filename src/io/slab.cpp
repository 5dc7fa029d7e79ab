#include "hjzones/slab.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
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

// The most nodes a range of an axis of n nodes cut into `parts` stores (its ghosts included).
int largest_stored(int n, int parts, int ghost) {
  int most = 0;
  for (int part = 0; part < parts; ++part) {
    int begin = 0, end = 0, stored_begin = 0, stored_end = 0;
    cut(n, parts, part, ghost, begin, end, stored_begin, stored_end);
    most = std::max(most, stored_end - stored_begin);
  }
  return most;
}

// The split P_0 x P_1 of `ranks` that stores the fewest nodes on its largest rank, the one with
// the larger P_0 among equals; {0, 0} when none fits.
std::array<int, 2> best_split(const SlabShape& shape, int ranks) {
  std::array<int, 2> best{0, 0};
  std::int64_t fewest = 0;
  for (int p0 = 1; p0 <= ranks; ++p0) {
    const int p1 = ranks / p0;
    if (ranks % p0 != 0 || p0 > shape.planes || p1 > shape.rows) continue;
    if ((p0 > 1 && shape.periodic[0]) || (p1 > 1 && shape.periodic[1])) continue;
    const std::int64_t stored = std::int64_t(largest_stored(shape.planes, p0, shape.ghost)) *
                                largest_stored(shape.rows, p1, shape.ghost);
    if (best[0] == 0 || stored <= fewest) best = {p0, p1}, fewest = stored;
  }
  return best;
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
  const std::array<int, 2> split = best_split(shape, ranks);
  if (split[0] == 0) {
    std::string fits;
    for (int k = 1; k <= 64; ++k)
      if (best_split(shape, k)[0] > 0) fits += (fits.empty() ? "" : ", ") + std::to_string(k);
    auto nodes = [&](int a) {
      return fmt::format("{}{}", a == 0 ? shape.planes : shape.rows,
                         shape.periodic[std::size_t(a)] ? " (periodic: never cut)" : "");
    };
    throw std::invalid_argument(fmt::format(
        "the grid's first two axes have {} x {} nodes; {} ranks would leave a rank without a "
        "node (a split of the ranks into P_0 x P_1 ranges of them; run with one of {}{} ranks)",
        nodes(0), nodes(1), ranks, fits,
        std::int64_t(shape.planes) * shape.rows > 64 ? ", ..." : ""));
  }
  Slab s;
  s.rank = rank;
  s.ranks = ranks;
  s.split = split;
  s.row_size = shape.row_size;
  cut(shape.planes, split[0], rank / split[1], shape.ghost, s.begin[0], s.end[0], s.stored_begin[0],
      s.stored_end[0]);
  cut(shape.rows, split[1], rank % split[1], shape.ghost, s.begin[1], s.end[1], s.stored_begin[1],
      s.stored_end[1]);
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
