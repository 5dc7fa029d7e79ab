// The instruments on the ranks of a distributed job (slab.hpp's SlabComm). Item i (a trial, a
// searched state) is computed on rank i mod K, and what the ranks computed is gathered on every
// rank in item order, so that each holds what one process would have computed, and all decide
// alike (a calibration's next margin). The items are independent and each one's result depends
// on its index alone, so the results are those of one process, whatever K.
//
// Records travel as doubles: every field is a double, a flag or an integer below 2^53, so the
// round trip is exact (NaN and infinities included). Each record type lists its fields once
// (fields), for the writer and the reader.
#pragma once

#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "hjzones/slab.hpp"
#include "hjzones/tightness.hpp"
#include "hjzones/verification.hpp"

namespace hjzones::detail {

inline bool distributed(const SlabComm* comm) {
  return comm && comm->ranks() > 1;
}
// Whether this rank computes item i.
inline bool owns(const SlabComm* comm, std::int64_t i) {
  return !distributed(comm) || i % comm->ranks() == comm->rank();
}

// Every rank's `mine`, concatenated in rank order, on every rank; `mine` itself on one rank.
inline std::vector<double> gather_to_all(SlabComm* comm, const std::vector<double>& mine) {
  if (!distributed(comm)) return mine;
  const int k = comm->ranks();
  std::vector<std::int64_t> sizes(std::size_t(k), 0);
  sizes[std::size_t(comm->rank())] = std::int64_t(mine.size());
  comm->sum_all(sizes);
  // One plane per rank, as long as the longest record list (slab_of: K planes on K ranks, uncut).
  const std::int64_t longest =
      std::max<std::int64_t>(1, *std::max_element(sizes.begin(), sizes.end()));
  std::vector<double> plane(std::size_t(longest), 0.0), all(std::size_t(k * longest));
  std::copy(mine.begin(), mine.end(), plane.begin());
  comm->gather_owned_to_all(plane.data(), sizeof(double), SlabShape{k, 1, longest, 0}, all.data());
  std::vector<double> out;
  for (int r = 0; r < k; ++r) {
    const auto first = all.begin() + std::ptrdiff_t(r * longest);
    out.insert(out.end(), first, first + std::ptrdiff_t(sizes[std::size_t(r)]));
  }
  return out;
}

// Whether any rank says yes.
inline bool any_rank(SlabComm* comm, bool yes) {
  if (!distributed(comm)) return yes;
  std::vector<std::int64_t> n{yes ? 1 : 0};
  comm->sum_all(n);
  return n[0] > 0;
}

// Each record type's fields, listed once for writing (T const) and reading alike; a
// counterexample without `searched`, which the gathered list renumbers.
template <class T, class U>
concept either = std::same_as<std::remove_const_t<T>, U>;
template <class A, either<TrajectoryValue> T>
void fields(A& a, T& v) {
  a.field(v.value), a.field(v.baseline), a.field(v.closest_distance), a.field(v.closest_time);
  a.field(v.hit_time), a.field(v.contact_time);
}
template <class A, either<Pose> T>
void fields(A& a, T& p) {
  a.field(p.x), a.field(p.y), a.field(p.heading), a.field(p.speed);
}
template <class A, either<WorldRun> T>
void fields(A& a, T& r) {
  a.field(r.step), a.field(r.ego), a.field(r.contender), a.field(r.value);
}
template <class A, either<Trial> T>
void fields(A& a, T& t) {
  a.field(t.index), a.field(t.state), a.field(t.zone_value), a.field(t.observed);
  a.field(t.profile), a.field(t.steering), a.field(t.value), a.field(t.closest_distance);
  a.field(t.closest_time), a.field(t.completing_runs), a.field(t.at_box_face);
  a.field(t.leaving_axis);
}
template <class A, either<SearchedState> T>
void fields(A& a, T& s) {
  a.field(s.index), a.field(s.state), a.field(s.zone_value), a.field(s.near_boundary);
  a.field(s.at_box_face), a.field(s.best_value), a.field(s.counterexample), a.field(s.evaluations);
}
template <class A, either<TightnessState> T>
void fields(A& a, T& s) {
  a.field(s.index), a.field(s.state), a.field(s.zone_value), a.field(s.raw_value);
  a.field(s.witnessed), a.field(s.best_value), a.field(s.leaving_axis), a.field(s.evaluations);
}
template <class A, either<Counterexample> T>
void fields(A& a, T& c) {
  a.field(c.index), a.field(c.state), a.field(c.zone_value), a.field(c.inputs);
  a.field(c.piece_seconds), a.field(c.value), a.field(c.leaving_axis), a.field(c.run);
}

// A number as one double; a vector as its size, then its elements; an array, its elements; a
// record, its fields.
struct RecordWriter {
  std::vector<double>& out;
  template <class T>
  requires std::is_arithmetic_v<T>
  void field(T x) { out.push_back(double(x)); }
  template <class T>
  void field(const std::vector<T>& v) {
    field(v.size());
    for (const T& x : v) field(x);
  }
  template <class T, std::size_t N>
  void field(const std::array<T, N>& v) {
    for (const T& x : v) field(x);
  }
  template <class T>
  requires std::is_class_v<T>
  void field(const T& record) { fields(*this, record); }
};
struct RecordReader {
  std::span<const double> in;
  std::size_t at = 0;
  bool done() const { return at == in.size(); }
  double take() {
    if (at >= in.size()) throw std::logic_error("verification ranks: a record cut short");
    return in[at++];
  }
  template <class T>
  requires std::is_arithmetic_v<T>
  void field(T& x) { x = T(take()); }
  template <class T>
  void field(std::vector<T>& v) {
    v.resize(static_cast<std::size_t>(take()));
    for (T& x : v) field(x);
  }
  template <class T, std::size_t N>
  void field(std::array<T, N>& v) {
    for (T& x : v) field(x);
  }
  template <class T>
  requires std::is_class_v<T>
  void field(T& record) { fields(*this, record); }
  template <class T>
  T record() {
    T x;
    field(x);
    return x;
  }
};

}  // namespace hjzones::detail
