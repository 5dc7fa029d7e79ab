// SlabComm over MPI: ghosts with non-blocking point-to-point messages, one per box of a
// neighbour's ghosts, described by subarray datatypes so that a strided face of the second axis
// needs no packing by hand (the requests kept between start_exchange and finish_exchange,
// tested in between); reductions with MPI_Allreduce (over one machine's ranks on the communicator
// MPI_Comm_split_type gives); the gathers with one message per rank.
#include "hjzones/mpi_comm.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cstdlib>
#include <deque>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace hjzones {

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw std::runtime_error("MPI: the library does not provide MPI_THREAD_FUNNELED");
  }
}

MpiSession::~MpiSession() {
  MPI_Finalize();
}

namespace {

// Nodes [begin_a, end_a) of axes 0 and 1 (empty if either range is).
struct Box {
  std::array<int, 2> begin{}, end{};
  bool empty() const { return end[0] <= begin[0] || end[1] <= begin[1]; }
};

Box intersect(const Box& a, const Box& b) {
  Box r;
  for (int k = 0; k < 2; ++k)
    r.begin[k] = std::max(a.begin[k], b.begin[k]), r.end[k] = std::min(a.end[k], b.end[k]);
  return r;
}

Box owned_box(const Slab& s) {
  return {s.begin, s.end};
}

// The four ghost boxes of a slab, the corners left out (slab.hpp): below and above its owned
// nodes along axis 0 (over its owned rows), then along axis 1 (over its owned planes).
std::array<Box, 4> ghost_boxes(const Slab& s) {
  return {Box{{s.stored_begin[0], s.begin[1]}, {s.begin[0], s.end[1]}},
          Box{{s.end[0], s.begin[1]}, {s.stored_end[0], s.end[1]}},
          Box{{s.begin[0], s.stored_begin[1]}, {s.end[0], s.begin[1]}},
          Box{{s.begin[0], s.end[1]}, {s.end[0], s.stored_end[1]}}};
}

MPI_Datatype element_type(std::size_t element_bytes) {
  if (element_bytes != 4 && element_bytes != 8)
    throw std::invalid_argument(fmt::format("MPI: entries of {} bytes", element_bytes));
  return element_bytes == 8 ? MPI_DOUBLE : MPI_FLOAT;
}

// A committed MPI datatype, freed on destruction.
class Datatype {
 public:
  Datatype() = default;
  explicit Datatype(MPI_Datatype t) : type_(t) { MPI_Type_commit(&type_); }
  ~Datatype() {
    if (type_ != MPI_DATATYPE_NULL) MPI_Type_free(&type_);
  }
  Datatype(Datatype&& o) noexcept : type_(std::exchange(o.type_, MPI_DATATYPE_NULL)) {}
  Datatype& operator=(Datatype&& o) noexcept {
    std::swap(type_, o.type_);
    return *this;
  }
  MPI_Datatype get() const { return type_; }

 private:
  MPI_Datatype type_ = MPI_DATATYPE_NULL;
};

// One row (the row_size points of a node of axis 1) as an MPI datatype.
Datatype row_type(std::size_t element_bytes, std::int64_t row_size) {
  if (row_size > INT_MAX)
    throw std::invalid_argument(
        fmt::format("MPI: a row of {} points exceeds a message's {} entries", row_size, INT_MAX));
  MPI_Datatype t{};
  MPI_Type_contiguous(int(row_size), element_type(element_bytes), &t);
  return Datatype(t);
}

// Box `b` of an array of rows that holds the nodes [origin_a, origin_a + extent_a) of axes 0, 1.
Datatype box_type(const Datatype& row, const Box& b, std::array<int, 2> origin,
                  std::array<int, 2> extent) {
  const int sizes[2] = {extent[0], extent[1]};
  const int subsizes[2] = {b.end[0] - b.begin[0], b.end[1] - b.begin[1]};
  const int starts[2] = {b.begin[0] - origin[0], b.begin[1] - origin[1]};
  MPI_Datatype t{};
  MPI_Type_create_subarray(2, sizes, subsizes, starts, MPI_ORDER_C, row.get(), &t);
  return Datatype(t);
}

// Box `b` of a slab's stored array, and of the whole grid's.
Datatype stored_box(const Datatype& row, const Box& b, const Slab& s) {
  return box_type(row, b, s.stored_begin, {s.stored(0), s.stored(1)});
}
Datatype global_box(const Datatype& row, const Box& b, const SlabShape& shape) {
  return box_type(row, b, {0, 0}, {shape.planes, shape.rows});
}

class MpiSlabComm final : public SlabComm {
 public:
  // The ranks of one machine: MPI's shared-memory split (one communicator per node).
  MpiSlabComm() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &machine_);
    MPI_Comm_size(machine_, &machine_ranks_);
  }
  // Freed unless MPI has ended already (a comm outliving its MpiSession: MPI frees it then).
  ~MpiSlabComm() override {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Comm_free(&machine_);
  }
  MpiSlabComm(const MpiSlabComm&) = delete;
  MpiSlabComm& operator=(const MpiSlabComm&) = delete;
  int rank() const override { return rank_; }
  int ranks() const override { return ranks_; }

  // Rank q sends rank p the part of its owned box in p's ghost box j, tagged j, which p receives:
  // both compute the same intersection.
  void start_exchange(void* values, std::size_t element_bytes, const SlabShape& shape) override {
    if (!pending_.empty())
      throw std::logic_error("MPI: a ghost exchange started while another is in flight");
    if (ranks_ == 1) return;
    const Slab me = slab_of(shape, ranks_, rank_);
    const Datatype row = row_type(element_bytes, shape.row_size);
    const std::array<Box, 4> mine = ghost_boxes(me);
    for (int q = 0; q < ranks_; ++q) {
      if (q == rank_) continue;
      const Slab other = slab_of(shape, ranks_, q);
      const std::array<Box, 4> theirs = ghost_boxes(other);
      for (int j = 0; j < 4; ++j) {
        const Box recv = intersect(mine[std::size_t(j)], owned_box(other));
        if (!recv.empty()) {
          types_.push_back(stored_box(row, recv, me));
          pending_.emplace_back();
          MPI_Irecv(values, 1, types_.back().get(), q, j, MPI_COMM_WORLD, &pending_.back());
        }
        const Box send = intersect(theirs[std::size_t(j)], owned_box(me));
        if (!send.empty()) {
          types_.push_back(stored_box(row, send, me));
          pending_.emplace_back();
          MPI_Isend(values, 1, types_.back().get(), q, j, MPI_COMM_WORLD, &pending_.back());
        }
      }
    }
  }

  void progress_exchange() override {
    if (pending_.empty()) return;
    int done = 0;
    MPI_Testall(int(pending_.size()), pending_.data(), &done, MPI_STATUSES_IGNORE);
  }

  void finish_exchange() override {
    MPI_Waitall(int(pending_.size()), pending_.data(), MPI_STATUSES_IGNORE);
    pending_.clear();
    types_.clear();
  }

  void max_all(std::span<double> v) override {
    MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  }
  void sum_all(std::span<std::int64_t> v) override {
    MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  }
  void sum_on_machine(std::span<double> v) override {
    MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_DOUBLE, MPI_SUM, machine_);
  }
  int ranks_on_machine() const override { return machine_ranks_; }

  void gather_owned(const void* values, std::size_t element_bytes, const SlabShape& shape,
                    void* global) override {
    const Datatype row = row_type(element_bytes, shape.row_size);
    const Slab me = slab_of(shape, ranks_, rank_);
    const Datatype mine = stored_box(row, owned_box(me), me);
    if (rank_ != 0) {
      MPI_Send(values, 1, mine.get(), 0, 1, MPI_COMM_WORLD);
      return;
    }
    for (int q = 0; q < ranks_; ++q) {
      const Datatype there = global_box(row, owned_box(slab_of(shape, ranks_, q)), shape);
      if (q == 0)
        MPI_Sendrecv(values, 1, mine.get(), 0, 1, global, 1, there.get(), 0, 1, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE);
      else
        MPI_Recv(global, 1, there.get(), q, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
  }

  // Each rank's owned box broadcast from it in turn, straight into its place in `global`.
  void gather_owned_to_all(const void* values, std::size_t element_bytes, const SlabShape& shape,
                           void* global) override {
    const Datatype row = row_type(element_bytes, shape.row_size);
    const Slab me = slab_of(shape, ranks_, rank_);
    {
      const Datatype mine = stored_box(row, owned_box(me), me);
      const Datatype there = global_box(row, owned_box(me), shape);
      MPI_Sendrecv(values, 1, mine.get(), rank_, 2, global, 1, there.get(), rank_, 2,
                   MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
    for (int q = 0; q < ranks_; ++q) {
      const Datatype there = global_box(row, owned_box(slab_of(shape, ranks_, q)), shape);
      MPI_Bcast(global, 1, there.get(), q, MPI_COMM_WORLD);
    }
  }

 private:
  int rank_ = 0, ranks_ = 1;
  MPI_Comm machine_ = MPI_COMM_NULL;
  int machine_ranks_ = 1;
  std::vector<MPI_Request> pending_;  // the exchange in flight
  std::deque<Datatype> types_;        // its messages' datatypes
};

}  // namespace

std::unique_ptr<SlabComm> mpi_world_comm() {
  return std::make_unique<MpiSlabComm>();
}

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

void mpi_abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();  // MPI_Abort does not return
}

}  // namespace hjzones
