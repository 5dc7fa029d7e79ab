// SlabComm over MPI: ghost planes with non-blocking point-to-point messages (the requests kept
// between start_exchange and finish_exchange, tested in between), reductions with
// MPI_Allreduce, the gather with one message per rank.
#include "hjzones/mpi_comm.hpp"

#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <memory>
#include <stdexcept>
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

// Planes [begin, end) (empty if end <= begin).
struct PlaneRange {
  int begin = 0, end = 0;
  bool empty() const { return end <= begin; }
};

PlaneRange intersect(int b0, int e0, int b1, int e1) {
  return {std::max(b0, b1), std::min(e0, e1)};
}

// One plane as an MPI datatype, so that message counts are plane counts.
class PlaneType {
 public:
  PlaneType(std::size_t element_bytes, std::int64_t plane_size) {
    if (plane_size > INT_MAX)
      throw std::invalid_argument(fmt::format(
          "MPI: a plane of {} points exceeds a message's {} entries", plane_size, INT_MAX));
    if (element_bytes != 4 && element_bytes != 8)
      throw std::invalid_argument(fmt::format("MPI: entries of {} bytes", element_bytes));
    const MPI_Datatype element = element_bytes == 8 ? MPI_DOUBLE : MPI_FLOAT;
    MPI_Type_contiguous(int(plane_size), element, &type_);
    MPI_Type_commit(&type_);
  }
  ~PlaneType() { MPI_Type_free(&type_); }
  PlaneType(const PlaneType&) = delete;
  PlaneType& operator=(const PlaneType&) = delete;
  MPI_Datatype get() const { return type_; }

 private:
  MPI_Datatype type_{};
};

class MpiSlabComm final : public SlabComm {
 public:
  MpiSlabComm() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
  }
  int rank() const override { return rank_; }
  int ranks() const override { return ranks_; }

  void start_exchange(void* values, std::size_t element_bytes, int planes, std::int64_t plane_size,
                      int ghost) override {
    if (!pending_.empty())
      throw std::logic_error("MPI: a ghost exchange started while another is in flight");
    if (ranks_ == 1) return;
    plane_ = std::make_unique<PlaneType>(element_bytes, plane_size);
    const PlaneType& plane = *plane_;
    const Slab me = slab_of(planes, plane_size, ranks_, rank_, ghost);
    auto* bytes = static_cast<char*>(values);
    auto at = [&](int p) {
      return bytes + std::size_t(p - me.stored_begin) * plane_size * element_bytes;
    };
    std::vector<MPI_Request>& requests = pending_;
    for (int q = 0; q < ranks_; ++q) {
      if (q == rank_) continue;
      const Slab other = slab_of(planes, plane_size, ranks_, q, ghost);
      // A lower rank's owned planes can only be ghosts above this rank's, and the other way.
      const PlaneRange send = q > rank_
                                  ? intersect(me.begin, me.end, other.stored_begin, other.begin)
                                  : intersect(me.begin, me.end, other.end, other.stored_end);
      const PlaneRange recv = q > rank_
                                  ? intersect(other.begin, other.end, me.end, me.stored_end)
                                  : intersect(other.begin, other.end, me.stored_begin, me.begin);
      if (!recv.empty()) {
        requests.emplace_back();
        MPI_Irecv(at(recv.begin), recv.end - recv.begin, plane.get(), q, 0, MPI_COMM_WORLD,
                  &requests.back());
      }
      if (!send.empty()) {
        requests.emplace_back();
        MPI_Isend(at(send.begin), send.end - send.begin, plane.get(), q, 0, MPI_COMM_WORLD,
                  &requests.back());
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
    plane_.reset();
  }

  void max_all(std::span<double> v) override {
    MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  }
  void sum_all(std::span<std::int64_t> v) override {
    MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  }

  void gather_owned(const void* values, std::size_t element_bytes, int planes,
                    std::int64_t plane_size, int ghost, void* global) override {
    const PlaneType plane(element_bytes, plane_size);
    const Slab me = slab_of(planes, plane_size, ranks_, rank_, ghost);
    const auto* mine = static_cast<const char*>(values) + me.owned_offset() * element_bytes;
    if (rank_ != 0) {
      MPI_Send(mine, me.owned_planes(), plane.get(), 0, 1, MPI_COMM_WORLD);
      return;
    }
    auto* out = static_cast<char*>(global);
    std::copy_n(mine, me.owned_size() * element_bytes, out);
    for (int q = 1; q < ranks_; ++q) {
      const Slab other = slab_of(planes, plane_size, ranks_, q, ghost);
      MPI_Recv(out + other.begin * plane_size * element_bytes, other.owned_planes(), plane.get(), q,
               1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
  }

  void gather_owned_to_all(const void* values, std::size_t element_bytes, int planes,
                           std::int64_t plane_size, int ghost, void* global) override {
    const PlaneType plane(element_bytes, plane_size);
    const Slab me = slab_of(planes, plane_size, ranks_, rank_, ghost);
    const auto n = std::size_t(ranks_);
    std::vector<int> counts(n), starts(n);
    for (int q = 0; q < ranks_; ++q) {
      const Slab other = slab_of(planes, plane_size, ranks_, q, ghost);
      counts[std::size_t(q)] = other.owned_planes(), starts[std::size_t(q)] = other.begin;
    }
    MPI_Allgatherv(static_cast<const char*>(values) + me.owned_offset() * element_bytes,
                   me.owned_planes(), plane.get(), global, counts.data(), starts.data(),
                   plane.get(), MPI_COMM_WORLD);
  }

 private:
  int rank_ = 0, ranks_ = 1;
  std::vector<MPI_Request> pending_;  // the exchange in flight
  std::unique_ptr<PlaneType> plane_;  // its plane type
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
