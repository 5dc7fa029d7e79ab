// How tight a zone is: the two-player search from states drawn inside it (tightness.hpp).

#include "hjzones/tightness.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "hjzones/zones.hpp"
#include "plan_search.hpp"

namespace hjzones {

void TightnessOptions::validate() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("TightnessOptions.{} {}", field, why));
  };
  if (states < 1) fail("states", fmt::format("must be >= 1, got {}", states));
  search.validate("TightnessOptions.search");
  if (threads < 0 || threads > max_threads)
    fail("threads", fmt::format("must be in [0, {}], got {}", max_threads, threads));
}

double binomial_lower_bound(std::int64_t k, std::int64_t n, double alpha) {
  if (n < 1 || k < 0 || k > n || !(alpha > 0 && alpha < 1))
    throw std::invalid_argument(fmt::format(
        "binomial_lower_bound: needs 0 <= k <= n, n >= 1 and 0 < alpha < 1, got k = {}, n = {}, "
        "alpha = {}",
        k, n, alpha));
  if (k == 0) return 0;
  if (k == n) return std::pow(alpha, 1.0 / double(n));
  // P(X >= k | n, p), summed in logarithms (the terms underflow for large n), rises with p.
  auto upper_tail = [&](double p) {
    const double lp = std::log(p), lq = std::log1p(-p);
    auto term = [&](std::int64_t j) {
      return std::lgamma(double(n) + 1) - std::lgamma(double(j) + 1) -
             std::lgamma(double(n - j) + 1) + double(j) * lp + double(n - j) * lq;
    };
    double top = -std::numeric_limits<double>::infinity();
    for (std::int64_t j = k; j <= n; ++j) top = std::max(top, term(j));
    double sum = 0;
    for (std::int64_t j = k; j <= n; ++j) sum += std::exp(term(j) - top);
    return std::exp(top) * sum;
  };
  double lo = 0, hi = double(k) / double(n);  // the bound lies below the estimate
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (upper_tail(mid) < alpha ? lo : hi) = mid;
  }
  return lo;
}

double TightnessSummary::witnessed_share() const {
  return states ? double(witnessed) / double(states) : 0.0;
}
double TightnessSummary::witnessed_lower_bound() const {
  return states ? binomial_lower_bound(witnessed, states) : 0.0;
}
double TightnessSummary::margin_lower_bound() const {
  return margin_states ? binomial_lower_bound(margin_witnessed, margin_states)
                       : std::numeric_limits<double>::quiet_NaN();
}

double TightnessSummary::margin_needed() const {
  return margin_states ? margin_added() * margin_lower_bound() : 0.0;
}

std::string TightnessSummary::report() const {
  std::string out = fmt::format(
      "{} {}: {} states drawn from the {} ({:.2f} % of the grid) and searched in {:.1f} s{}\n",
      maneuver, dataset, states, dataset, 100 * zone_fraction, seconds,
      interrupted ? " (interrupted)" : "");
  if (states == 0) return out;
  // "w of n (share, at least its bound); k more leaving the box first"
  auto part = [](std::int64_t w, std::int64_t n, std::int64_t leave) {
    if (n == 0) return std::string("none drawn");
    return fmt::format(
        "{} of {} ({:.1f} %, at least {:.1f} % at 95 % confidence; {} more "
        "leaving the box first)",
        w, n, 100 * double(w) / double(n), 100 * binomial_lower_bound(w, n), leave);
  };
  const double low = witnessed_lower_bound();
  out += fmt::format("  a collision found along a path inside the grid's box from {}\n",
                     part(witnessed, states, leaving));
  out += fmt::format(
      "  so at least {:.2f} % of the grid is a collision set, and at most {:.2f} points of the "
      "{}'s {:.2f} % may be spared\n",
      100 * low * zone_fraction, 100 * (1 - low) * zone_fraction, dataset, 100 * zone_fraction);
  if (margin == ValueMargin{}) return out;
  out += fmt::format("  inside the set the solve gave (V + m <= 0, {:.2f} % of the grid): {}\n",
                     100 * raw_fraction, part(raw_witnessed, raw_states, raw_leaving));
  out += fmt::format("  added by the value margin {} ({:.2f} points): {}\n", margin.describe(),
                     100 * margin_added(), part(margin_witnessed, margin_states, margin_leaving));
  if (margin_states)
    out += fmt::format("  so any complete zone adds at least {:.2f} points to the solve's set\n",
                       100 * margin_needed());
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;

template <class Ck>
TightnessResult tightness_of(const Ck& c, const TightnessOptions& o, const ValueMargin& margin,
                             const VerificationProgress& progress, Clock::time_point start,
                             SlabComm* ranks) {
  TightnessResult r;
  for (const Axis& a : c.axes) r.axis_names.push_back(a.name);
  const int n = o.states;
  r.states.resize(std::size_t(n));
  std::vector<char> finished(std::size_t(n), 0);
  const bool stop = detail::for_each_item(
      n, o.threads, finished, progress,
      [&](std::int64_t i) {
        const auto drawn =
            detail::draw_state(c, o.seed, i, o.at_start, [](double v) { return v <= 0; });
        if (!drawn)
          throw std::runtime_error(
              fmt::format("no state with V <= 0 found in {} random draws: the {} is empty",
                          detail::max_draws, to_string(o.dataset)));
        TightnessState s;
        s.index = i;
        s.state.assign(drawn->first.begin(), drawn->first.end());
        s.zone_value = drawn->second;
        s.raw_value = s.zone_value +
                      margin.at(margin.per_clearance == 0 ? 0.0 : clearance(c.scenario, s.state));
        detail::PlanSearch<Ck> search(c, o.search);
        const auto best = search.search(drawn->first);
        s.best_value = best.value;
        s.evaluations = best.evaluations;
        if (best.value <= 0) {
          JointTrajectory<Ck::NJ> tr;
          const TrajectoryValue fine = search.evaluate(best.plan.data(), reference_step, &tr);
          if (fine.value <= 0) {
            s.witnessed = true;
            const double hit = c.zone ? fine.hit_time : fine.contact_time;
            s.leaving_axis = c.leaving_axis(tr.states, std::size_t(std::lround(hit / tr.step)));
          }
        }
        r.states[std::size_t(i)] = std::move(s);
      },
      ranks);
  detail::gather_items(
      ranks, n, finished,
      [&](detail::RecordWriter& w, std::int64_t i) { w.field(r.states[std::size_t(i)]); },
      [&](detail::RecordReader& rd) {
        TightnessState s = rd.record<TightnessState>();
        const std::int64_t i = s.index;
        r.states[std::size_t(i)] = std::move(s);
        return i;
      });
  std::vector<TightnessState> kept;
  for (int i = 0; i < n; ++i)
    if (finished[std::size_t(i)]) kept.push_back(std::move(r.states[std::size_t(i)]));
  r.states = std::move(kept);

  TightnessSummary& s = r.summary;
  s.dataset = std::string(to_string(o.dataset));
  s.maneuver = std::string(Ck::Maneuver::title);
  s.interrupted = stop;
  s.margin = margin;
  for (const TightnessState& x : r.states) {
    const bool inside = x.witnessed && x.leaving_axis < 0, leaves = x.witnessed && !inside;
    const bool raw = x.raw_value <= 0;
    ++s.states, ++(raw ? s.raw_states : s.margin_states);
    s.witnessed += inside, (raw ? s.raw_witnessed : s.margin_witnessed) += inside;
    s.leaving += leaves, (raw ? s.raw_leaving : s.margin_leaving) += leaves;
  }
  const std::span<const float> values = c.zone_file.values(o.dataset);
  s.zone_fraction = zone_fraction(values);
  if (margin == ValueMargin{}) {
    s.raw_fraction = s.zone_fraction;
  } else {
    std::vector<float> raw(values.begin(), values.end());
    raise_by_margin(c.scenario, raw, margin);
    s.raw_fraction = zone_fraction(raw);
  }
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

}  // namespace

TightnessResult measure_tightness(const Zone& zone, const TightnessOptions& options,
                                  const VerificationProgress& progress, SlabComm* ranks) {
  options.validate();
  const auto start = Clock::now();
  const ValueMargin& margin =
      options.dataset == ZoneDataset::Zone ? zone.value_margin() : zone.baseline_value_margin();
  return detail::visit_checker(zone, options.dataset, options.safety_buffer, [&](const auto& c) {
    return tightness_of(c, options, margin, progress, start, ranks);
  });
}

}  // namespace hjzones
