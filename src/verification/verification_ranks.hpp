// The instruments on the ranks of a distributed job (slab.hpp's SlabComm). Item i (a trial, a
// searched state) is computed on rank i mod K, and what the ranks computed is gathered on every
// rank in item order, so that each holds what one process would have computed, and all decide
// alike (a calibration's next margin). The items are independent and each one's result depends
// on its index alone, so the results are those of one process, whatever K.
//
// Records travel as doubles: every field is a double, a flag or an integer below 2^53, so the
// round trip is exact (NaN and infinities included).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "hjzones/slab.hpp"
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
  // One plane per rank, as long as the longest record list (slab_of: K planes on K ranks).
  const std::int64_t longest =
      std::max<std::int64_t>(1, *std::max_element(sizes.begin(), sizes.end()));
  std::vector<double> plane(std::size_t(longest), 0.0), all(std::size_t(k * longest));
  std::copy(mine.begin(), mine.end(), plane.begin());
  comm->gather_owned_to_all(plane.data(), sizeof(double), k, longest, 0, all.data());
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

struct RecordWriter {
  std::vector<double>& out;
  void put(double x) { out.push_back(x); }
  void put(const std::vector<double>& v) {
    put(double(v.size()));
    out.insert(out.end(), v.begin(), v.end());
  }
};
struct RecordReader {
  std::span<const double> in;
  std::size_t at = 0;
  bool done() const { return at == in.size(); }
  double take() {
    if (at >= in.size()) throw std::logic_error("verification ranks: a record cut short");
    return in[at++];
  }
  std::int64_t take_int() { return std::int64_t(take()); }
  std::vector<double> take_vector() {
    std::vector<double> v(static_cast<std::size_t>(take_int()));
    for (double& x : v) x = take();
    return v;
  }
};

inline void put(RecordWriter& w, const TrajectoryValue& v) {
  for (double x :
       {v.value, v.baseline, v.closest_distance, v.closest_time, v.hit_time, v.contact_time})
    w.put(x);
}
inline TrajectoryValue take_value(RecordReader& r) {
  TrajectoryValue v;
  for (double* x :
       {&v.value, &v.baseline, &v.closest_distance, &v.closest_time, &v.hit_time, &v.contact_time})
    *x = r.take();
  return v;
}

inline void put(RecordWriter& w, const Trial& t) {
  w.put(double(t.index));
  w.put(t.state);
  for (double x : {t.zone_value, double(t.observed), double(t.profile), double(t.steering), t.value,
                   t.closest_distance, t.closest_time, double(t.completing_runs),
                   double(t.at_box_face), double(t.leaving_axis)})
    w.put(x);
}
inline Trial take_trial(RecordReader& r) {
  Trial t;
  t.index = r.take_int();
  t.state = r.take_vector();
  t.zone_value = r.take();
  t.observed = r.take() != 0;
  t.profile = int(r.take_int());
  t.steering = int(r.take_int());
  t.value = r.take();
  t.closest_distance = r.take();
  t.closest_time = r.take();
  t.completing_runs = int(r.take_int());
  t.at_box_face = r.take() != 0;
  t.leaving_axis = int(r.take_int());
  return t;
}

inline void put(RecordWriter& w, const SearchedState& s) {
  w.put(double(s.index));
  w.put(s.state);
  for (double x : {s.zone_value, double(s.near_boundary), double(s.at_box_face), s.best_value,
                   double(s.counterexample), double(s.evaluations)})
    w.put(x);
}
inline SearchedState take_searched(RecordReader& r) {
  SearchedState s;
  s.index = r.take_int();
  s.state = r.take_vector();
  s.zone_value = r.take();
  s.near_boundary = r.take() != 0;
  s.at_box_face = r.take() != 0;
  s.best_value = r.take();
  s.counterexample = r.take() != 0;
  s.evaluations = int(r.take_int());
  return s;
}

inline void put(RecordWriter& w, const std::vector<Pose>& path) {
  w.put(double(path.size()));
  for (const Pose& p : path)
    for (double x : {p.x, p.y, p.heading, p.speed}) w.put(x);
}
inline std::vector<Pose> take_path(RecordReader& r) {
  std::vector<Pose> path(static_cast<std::size_t>(r.take_int()));
  for (Pose& p : path) p = {r.take(), r.take(), r.take(), r.take()};
  return path;
}

// Without `searched`, which the gathered list renumbers.
inline void put(RecordWriter& w, const Counterexample& c) {
  w.put(double(c.index));
  w.put(c.state);
  w.put(c.zone_value);
  w.put(double(c.inputs.size()));
  for (const auto& in : c.inputs)
    for (double x : in) w.put(x);
  w.put(c.piece_seconds);
  put(w, c.value);
  w.put(double(c.leaving_axis));
  w.put(c.run.step);
  put(w, c.run.ego);
  put(w, c.run.contender);
  put(w, c.run.value);
}
inline Counterexample take_counterexample(RecordReader& r) {
  Counterexample c;
  c.index = r.take_int();
  c.state = r.take_vector();
  c.zone_value = r.take();
  c.inputs.resize(static_cast<std::size_t>(r.take_int()));
  for (auto& in : c.inputs)
    for (double& x : in) x = r.take();
  c.piece_seconds = r.take();
  c.value = take_value(r);
  c.leaving_axis = int(r.take_int());
  c.run.step = r.take();
  c.run.ego = take_path(r);
  c.run.contender = take_path(r);
  c.run.value = take_value(r);
  return c;
}

}  // namespace hjzones::detail
