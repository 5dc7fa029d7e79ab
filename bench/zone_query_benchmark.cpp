// Zone query speed (zone.hpp) on the shipped full-resolution grids: the 6D turn
// (scenarios/turn90.toml) and the 7D lane change (scenarios/lane_change.toml), values synthetic
// (the speed does not depend on them), states uniform in the box (the worst case for the caches:
// real objects cluster).
//  - single-query latency: each of 200,000 queries timed alone with steady_clock, the clock's own
//    cost (the median of an empty timed pair) subtracted; median and 99th percentile, the median
//    of 5 repetitions; for states all over the box and for states near each other.
//  - batch throughput: Zone::value over 2,000,000 states, 1 and 2 threads, queries/s; the bytes
//    a query needs from memory are its distinct 64-byte cache lines among the 2^N corners, so
//    the memory-bandwidth bound is (read bandwidth) / (lines x 64 B), with the read bandwidth
//    measured here (a sum over a 1 GiB array on huge pages like the zone's values, same threads).
// Usage: zone_query_benchmark [SCENARIO_DIR]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "hjzones/aligned_array.hpp"
#include "hjzones/scenario.hpp"
#include "hjzones/zone.hpp"

namespace {

using namespace hjzones;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

Zone synthetic_zone(const std::string& scenario_path) {
  std::ifstream in(scenario_path);
  if (!in) throw std::runtime_error(scenario_path + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  ZoneFile f;
  f.scenario = parse_scenario(text.str(), scenario_path);
  f.header.axes = f.scenario.axes;
  f.zone.resize(std::size_t(point_count(f.scenario.axes)));
  const std::int64_t n = std::int64_t(f.zone.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i)
    f.zone[std::size_t(i)] = float((i * 2654435761u) % 1000) - 500;
  return Zone(std::move(f));
}

std::vector<double> uniform_states(const Zone& z, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> s;
  s.reserve(n * std::size_t(z.rank()));
  for (std::size_t i = 0; i < n; ++i)
    for (const Axis& a : z.axes())
      s.push_back(std::uniform_real_distribution(a.lower, a.upper)(rng));
  return s;
}

// `count` states within a tenth of each axis's range of the first of `states`.
std::vector<double> near_states(const Zone& z, const std::vector<double>& states,
                                std::size_t count) {
  std::mt19937_64 rng(9);
  std::vector<double> s;
  for (std::size_t i = 0; i < count; ++i)
    for (int k = 0; k < z.rank(); ++k) {
      const Axis& a = z.axes()[k];
      const double r = 0.05 * (a.upper - a.lower);
      const double c = std::clamp(states[k], a.lower + r, a.upper - r);
      s.push_back(std::uniform_real_distribution(c - r, c + r)(rng));
    }
  return s;
}

// AnonHugePages of this process (advise_huge_pages is best effort), MB; 0 where unknown.
double huge_page_megabytes() {
  std::ifstream in("/proc/self/smaps_rollup");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("AnonHugePages:", 0) == 0) return std::stod(line.substr(14)) / 1024;
  return 0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The distinct cache lines of a query's 2^N corners, averaged over `states`.
double cache_lines_per_query(const Zone& z, const std::vector<double>& states, std::size_t count) {
  const int d = z.rank();
  const std::vector<std::int64_t> stride = row_major_strides(z.axes());
  double total = 0;
  for (std::size_t q = 0; q < count; ++q) {
    std::vector<std::int64_t> lo(d), hi(d);
    for (int k = 0; k < d; ++k) {
      const Axis& a = z.axes()[k];
      const double t = (states[q * d + k] - a.lower) / a.spacing();
      const int i = std::min(int(t), a.periodic ? a.points - 1 : a.points - 2);
      lo[k] = i, hi[k] = a.periodic && i + 1 == a.points ? 0 : i + 1;
    }
    std::set<std::int64_t> lines;
    for (std::uint32_t m = 0; m < (1u << d); ++m) {
      std::int64_t f = 0;
      for (int k = 0; k < d; ++k) f += (m >> k & 1u ? hi[k] : lo[k]) * stride[k];
      lines.insert(f * 4 / 64);
    }
    total += double(lines.size());
  }
  return total / double(count);
}

// Bytes/s of a parallel sum over a 1 GiB float array (the read side of STREAM).
double read_bandwidth(int threads) {
  static AlignedArray<float> a(std::size_t(1) << 28);
  const std::int64_t n = std::int64_t(a.size());
  float* p = a.data();
  advise_huge_pages(p, a.size() * sizeof(float));  // as the zone's values: the higher bound
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t i = 0; i < n; ++i) p[i] = 1.0f;
  std::vector<double> rates;
  for (int r = 0; r < 5; ++r) {
    const auto t = Clock::now();
    double sum = 0;
#pragma omp parallel for simd schedule(static) num_threads(threads) reduction(+ : sum)
    for (std::int64_t i = 0; i < n; ++i) sum += p[i];
    rates.push_back(double(n) * 4 / seconds_since(t));
    if (sum != double(n)) std::fprintf(stderr, "read_bandwidth: bad sum\n");
  }
  return median(rates);
}

void run(const std::string& name, const std::string& scenario_path) {
  const Zone z = synthetic_zone(scenario_path);
  const int d = z.rank();
  fmt::print("{}: {}D, {} points ({:.0f} MB), {:.0f} MB of the process on huge pages\n", name, d,
             z.values().size(), z.values().size() * 4 / 1e6, huge_page_megabytes());
  const std::vector<double> states = uniform_states(z, 2'000'000, 5);

  // Single queries, each timed alone: from states all over the box (most corners miss the
  // caches), then from 1,000 states in one cell's neighbourhood (the corners cached: the
  // arithmetic alone, as for the objects of a frame near each other).
  const std::vector<double> near = near_states(z, states, 1000);
  double sink = 0;
  for (const auto* set : {&states, &near}) {
    const std::size_t count = set->size() / std::size_t(d), single = 200'000;
    std::vector<double> medians, p99s;
    for (int rep = 0; rep < 5; ++rep) {
      std::vector<double> empty(single), ns(single);
      for (std::size_t q = 0; q < single; ++q) {
        const auto a = Clock::now();
        const auto b = Clock::now();
        empty[q] = std::chrono::duration<double, std::nano>(b - a).count();
      }
      const double clock_cost = median(empty);
      for (std::size_t q = 0; q < single; ++q) {
        const std::size_t i = (q + rep * single) % count;
        const auto a = Clock::now();
        sink += z.value(std::span<const double>(&(*set)[i * d], std::size_t(d)));
        const auto b = Clock::now();
        ns[q] = std::chrono::duration<double, std::nano>(b - a).count() - clock_cost;
      }
      std::sort(ns.begin(), ns.end());
      medians.push_back(ns[single / 2]);
      p99s.push_back(ns[single * 99 / 100]);
    }
    fmt::print(
        "  single query, {}: median {:.0f} ns, 99th percentile {:.0f} ns (medians of 5 x {})\n",
        set == &states ? "states all over the box" : "states near each other", median(medians),
        median(p99s), single);
  }

  const double lines = cache_lines_per_query(z, states, 20'000);
  std::vector<double> out(2'000'000);
  for (int threads : {1, 2}) {
    std::vector<double> rates;
    for (int rep = 0; rep < 5; ++rep) {
      const auto t = Clock::now();
      z.value(states, out, ZoneDataset::Zone, threads);
      rates.push_back(double(out.size()) / seconds_since(t));
      sink += out[out.size() / 2];
    }
    const double bw = read_bandwidth(threads);
    const double bound = bw / (lines * 64);
    fmt::print(
        "  batch, {} thread{}: {:.2f} M queries/s (median of 5 x 2,000,000); {:.1f} cache lines a "
        "query, read bandwidth {:.1f} GB/s: bound {:.2f} M queries/s, {:.2f}x from it\n",
        threads, threads > 1 ? "s" : "", median(rates) / 1e6, lines, bw / 1e9, bound / 1e6,
        bound / median(rates));
  }
  if (sink == 12345.678) fmt::print("\n");  // keeps the queries from being optimised away
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : HJZONES_SCENARIO_DIR;
  try {
    run("turn (6D)", dir + "/turn90.toml");
    run("lane change (7D)", dir + "/lane_change.toml");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "zone_query_benchmark: %s\n", e.what());
    return 1;
  }
  return 0;
}
