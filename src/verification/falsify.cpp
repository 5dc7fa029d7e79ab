// The two-player counterexample search (verification.hpp).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "hjzones/verification.hpp"
#include "plan_search.hpp"

namespace hjzones {

void PlanSearchOptions::validate(std::string_view owner) const {
  auto fail = [&](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("{}.{} {}", owner, field, why));
  };
  if (pieces < 1 || pieces > 16) fail("pieces", fmt::format("must be in 1..16, got {}", pieces));
  if (evaluations < 100) fail("evaluations", fmt::format("must be >= 100, got {}", evaluations));
  if (!(search_step > 0 && search_step <= 0.25))
    fail("search_step", fmt::format("must be in (0, 0.25] s, got {}", search_step));
  if (!(margin >= 0 && std::isfinite(margin)))
    fail("margin", fmt::format("must be >= 0, got {}", margin));
}

void FalsifyOptions::validate() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("FalsifyOptions.{} {}", field, why));
  };
  if (states < 1) fail("states", fmt::format("must be >= 1, got {}", states));
  if (!(band > 0 && std::isfinite(band))) fail("band", fmt::format("must be > 0, got {}", band));
  if (!(random_share >= 0 && random_share <= 1))
    fail("random_share", fmt::format("must be in [0, 1], got {}", random_share));
  search.validate("FalsifyOptions.search");
  if (threads < 0 || threads > max_threads)
    fail("threads", fmt::format("must be in [0, {}], got {}", max_threads, threads));
}

namespace {

using Clock = std::chrono::steady_clock;

template <class Ck>
FalsifyResult falsify_maneuver(const Ck& c, const FalsifyOptions& o,
                               const VerificationProgress& progress, Clock::time_point start,
                               SlabComm* ranks) {
  using M = typename Ck::Maneuver;
  FalsifyResult r;
  for (const Axis& a : c.axes) r.axis_names.push_back(a.name);
  const int n = o.states;
  const int near = int(std::lround(n * (1 - o.random_share)));
  r.searched.resize(std::size_t(n));
  std::vector<std::optional<Counterexample>> found(static_cast<std::size_t>(n));
  std::vector<char> finished(std::size_t(n), 0);
  const bool stop = detail::for_each_item(
      n, o.threads, finished, progress,
      [&](std::int64_t i) {
        // Outside the zone, near its boundary for the first `near` states.
        const bool near_boundary = i < near;
        const auto drawn = detail::draw_state(c, o.seed, i, o.at_start, [&](double v) {
          return v > 0 && (!near_boundary || v <= o.band);
        });
        if (!drawn)
          throw std::runtime_error(
              fmt::format("no state with 0 < V{} found in {} random draws: the zone fills its grid",
                          near_boundary ? fmt::format(" <= {}", o.band) : "", detail::max_draws));
        SearchedState s;
        s.index = i;
        s.state.assign(drawn->first.begin(), drawn->first.end());
        s.zone_value = drawn->second;
        s.near_boundary = near_boundary;
        s.at_box_face = c.at_box_face(drawn->first);
        detail::PlanSearch<Ck> search(c, o.search);
        const auto best = search.search(drawn->first);
        s.best_value = best.value;
        s.evaluations = best.evaluations;
        if (s.best_value <= 0) {
          JointTrajectory<Ck::NJ> tr;
          const TrajectoryValue fine = search.evaluate(best.plan.data(), reference_step, &tr);
          if (fine.value <= 0) {  // J_baseline for the baseline (no completion asked)
            s.counterexample = true;
            Counterexample ce;
            ce.index = i;
            ce.state = s.state;
            ce.zone_value = s.zone_value;
            ce.piece_seconds = c.scenario.horizon / o.search.pieces;
            ce.inputs = search.piece_inputs(best.plan);
            ce.value = fine;
            const double hit = c.zone ? fine.hit_time : fine.contact_time;
            ce.leaving_axis = c.leaving_axis(tr.states, std::size_t(std::lround(hit / tr.step)));
            ce.run = c.world_run(tr, fine);
            found[std::size_t(i)] = std::move(ce);
          }
        }
        r.searched[std::size_t(i)] = std::move(s);
      },
      ranks);
  detail::gather_items(
      ranks, n, finished,
      [&](detail::RecordWriter& w, std::int64_t i) {
        w.field(r.searched[std::size_t(i)]);
        w.field(found[std::size_t(i)].has_value());
        if (found[std::size_t(i)]) w.field(*found[std::size_t(i)]);
      },
      [&](detail::RecordReader& rd) {
        SearchedState s = rd.record<SearchedState>();
        const std::int64_t i = s.index;
        r.searched[std::size_t(i)] = std::move(s);
        if (rd.take() != 0) found[std::size_t(i)] = rd.record<Counterexample>();
        return i;
      });
  std::vector<SearchedState> kept;
  for (int i = 0; i < n; ++i) {
    if (!finished[std::size_t(i)]) continue;
    if (found[std::size_t(i)]) {
      found[std::size_t(i)]->searched = int(kept.size());
      r.counterexamples.push_back(std::move(*found[std::size_t(i)]));
    }
    kept.push_back(std::move(r.searched[std::size_t(i)]));
  }
  r.searched = std::move(kept);

  FalsifySummary& s = r.summary;
  s.dataset = std::string(to_string(o.dataset));
  s.maneuver = std::string(M::title);
  s.interrupted = stop;
  s.states = std::int64_t(r.searched.size());
  double top = 0;
  for (const SearchedState& x : r.searched) s.near_boundary += x.near_boundary;
  for (const Counterexample& ce : r.counterexamples) top = std::max(top, ce.zone_value);
  s.histogram.assign(std::size_t(std::max(1.0, std::ceil(top / 0.5))), 0);
  std::vector<std::int64_t> leaving(r.axis_names.size(), 0);
  for (const Counterexample& ce : r.counterexamples) {
    ++s.counterexamples;
    const SearchedState& from = r.searched[std::size_t(ce.searched)];
    s.near_counterexamples += from.near_boundary;
    s.face_counterexamples += from.at_box_face;
    s.leaving_counterexamples += ce.leaves_box();
    if (ce.leaves_box()) ++leaving[std::size_t(ce.leaving_axis)];
    if (!ce.leaves_box()) s.max_inside_value = std::max(s.max_inside_value, ce.zone_value);
    s.max_value = std::max(s.max_value, ce.zone_value);
    s.mean_value += ce.zone_value;
    ++s.histogram[std::min(s.histogram.size() - 1, std::size_t(ce.zone_value / 0.5))];
  }
  for (std::size_t k = 0; k < leaving.size(); ++k)
    if (leaving[k] > 0) s.leaving_by_axis.emplace_back(r.axis_names[k], leaving[k]);
  if (s.counterexamples) s.mean_value /= double(s.counterexamples);
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

}  // namespace

FalsifyResult falsify_zone(const Zone& zone, const FalsifyOptions& options,
                           const VerificationProgress& progress, SlabComm* ranks) {
  options.validate();
  const auto start = Clock::now();  // the checker's model included
  return detail::visit_checker(zone, options.dataset, options.safety_buffer, [&](const auto& c) {
    return falsify_maneuver(c, options, progress, start, ranks);
  });
}

std::string FalsifySummary::report() const {
  auto leaving_along = [&] {
    std::vector<std::string> parts;
    for (const auto& [axis, count] : leaving_by_axis)
      parts.push_back(fmt::format("{} {}", axis, count));
    return parts.empty() ? std::string() : fmt::format(" (first along {})", fmt::join(parts, ", "));
  };
  std::string out = fmt::format(
      "{} {}: {} states searched ({} near the boundary) in {:.1f} s, {:.1f} states/s{}\n", maneuver,
      dataset, states, near_boundary, seconds, seconds > 0 ? double(states) / seconds : 0.0,
      interrupted ? " (interrupted)" : "");
  out += fmt::format(
      "  counterexamples: {} ({:.1f} %; {} of them near the boundary)", counterexamples,
      states ? 100.0 * double(counterexamples) / double(states) : 0.0, near_counterexamples);
  if (counterexamples)
    out += fmt::format(
        ", zone value mean {:.2f}, max {:.2f}\n  {} of them from within a cell of a box face, {} "
        "leaving the box before the collision{}; the largest zone value of those that stay "
        "inside {:.2f}",
        mean_value, max_value, face_counterexamples, leaving_counterexamples, leaving_along(),
        max_inside_value);
  out += "\n";
  if (counterexamples) {
    out += "  by zone value (empty bins left out):";
    for (std::size_t b = 0; b < histogram.size(); ++b)
      if (histogram[b] > 0)
        out +=
            fmt::format(" ({:.1f}, {:.1f}] {}", 0.5 * double(b), 0.5 * double(b + 1), histogram[b]);
    out += "\n";
  }
  return out;
}

}  // namespace hjzones
