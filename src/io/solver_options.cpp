#include "hjzones/solver_options.hpp"

#include <omp.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "hjzones/schemes.hpp"

namespace hjzones {

void SchemeOptions::apply(Accuracy preset) {
  switch (preset) {
    case Accuracy::Low:
      scheme = SpatialScheme::Upwind1, rk_order = 1, cfl = 0.75;
      break;
    case Accuracy::Medium:
      scheme = SpatialScheme::ENO2, rk_order = 2, cfl = 0.75;
      break;
    case Accuracy::High:
      scheme = SpatialScheme::WENO5, rk_order = 3, cfl = 0.75;
      break;
    case Accuracy::VeryHigh:
      scheme = SpatialScheme::WENO5, rk_order = 3, cfl = 0.5;
      break;
  }
}

namespace {
[[noreturn]] void fail(const std::string& msg) {
  throw std::invalid_argument("solver options: " + msg);
}
}  // namespace

int team_size(int threads, std::string_view what) {
  if (threads < 0 || threads > max_threads)
    throw std::invalid_argument(fmt::format("{}: threads = {} must be in [0, {}] (0: all cores)",
                                            what, threads, max_threads));
  return threads > 0 ? threads : omp_get_max_threads();
}

void SchemeOptions::validate() const {
  if (rk_order < 1 || rk_order > 3) fail(fmt::format("rk_order = {} must be 1, 2 or 3", rk_order));
  if (!(cfl > 0.0 && cfl <= 1.0)) fail(fmt::format("cfl = {} must be in (0, 1]", cfl));
  const double stable = largest_cfl(scheme, rk_order);
  if (stable == 0)
    fail(
        fmt::format("rk_order = 1 (forward Euler) with scheme = {} is unstable at every cfl: "
                    "use rk_order = 2 or 3 (or scheme = upwind1)",
                    to_string(scheme)));
  if (cfl > stable)
    fail(
        fmt::format("cfl = {} with scheme = {} and rk_order = {} must be at most {} (above it "
                    "the solve is unstable)",
                    cfl, to_string(scheme), rk_order, stable));
  if (threads < 0 || threads > max_threads)
    fail(
        fmt::format("threads = {} must be in [0, {}] (0: OpenMP's default)", threads, max_threads));
  if (!(step_limit >= 1)) fail(fmt::format("step_limit = {} must be >= 1", step_limit));
}

void SolveProblem::validate() const {
  if (!(horizon > 0.0) || !std::isfinite(horizon))
    fail(fmt::format("horizon = {} must be a finite number > 0", horizon));
  if (max_steps < 1) fail(fmt::format("max_steps = {} must be >= 1", max_steps));
  if (!(start_time >= 0.0 && start_time <= horizon))
    fail(fmt::format("start_time = {} must be in [0, horizon = {}]", start_time, horizon));
  double prev = 0.0;
  for (std::size_t i = 0; i < snapshot_times.size(); ++i) {
    const double t = snapshot_times[i];
    if (!(t > prev) || t > horizon)
      fail(fmt::format("snapshot_times[{}] = {} must be increasing and in (0, horizon = {}]", i, t,
                       horizon));
    prev = t;
  }
}

std::string_view to_string(SpatialScheme s) {
  return with_scheme(s, []<class S>() { return S::name; });
}
int ghost_width(SpatialScheme s) {
  return with_scheme(s, []<class S>() { return S::ghost_width; });
}
double largest_cfl(SpatialScheme s, int rk_order) {
  if (rk_order < 1 || rk_order > 3)
    throw std::invalid_argument(fmt::format("rk_order = {} must be 1, 2 or 3", rk_order));
  return with_scheme(s, [&]<class S>() { return S::largest_cfl[rk_order - 1]; });
}
std::string_view scheme_names() {
  static const std::string names = [] {
    std::string joined;
    for (std::string_view n : Schemes::names)
      joined += (joined.empty() ? "" : "|") + std::string(n);
    return joined;
  }();
  return names;
}
std::string_view to_string(Dissipation d) {
  switch (d) {
    case Dissipation::GlobalLF:
      return "global";
    case Dissipation::LocalLF:
      return "local";
    case Dissipation::Godunov:
      return "godunov";
  }
  throw std::invalid_argument("dissipation = " + std::to_string(int(d)) + " is not one of " +
                              std::string(dissipation_names));
}
std::string_view to_string(Boundary b) {
  switch (b) {
    case Boundary::Extrapolate:
      return "extrapolate";
    case Boundary::Constant:
      return "constant";
  }
  throw std::invalid_argument("boundary = " + std::to_string(int(b)) + " is not one of " +
                              std::string(boundary_names));
}
std::string_view to_string(ReachMode m) {
  return m == ReachMode::Set ? "set" : "tube";
}
namespace {
[[noreturn]] void bad(std::string_view what, std::string_view got, std::string_view allowed) {
  throw std::invalid_argument(fmt::format("{} '{}' is not one of {}", what, got, allowed));
}
}  // namespace

SpatialScheme parse_scheme(std::string_view s) {
  for (std::size_t i = 0; i < Schemes::size; ++i)
    if (s == Schemes::names[i]) return Schemes::ids[i];
  bad("scheme", s, scheme_names());
}
Dissipation parse_dissipation(std::string_view s) {
  if (s == "global") return Dissipation::GlobalLF;
  if (s == "local") return Dissipation::LocalLF;
  if (s == "godunov") return Dissipation::Godunov;
  bad("dissipation", s, dissipation_names);
}
Boundary parse_boundary(std::string_view s) {
  if (s == "extrapolate") return Boundary::Extrapolate;
  if (s == "constant") return Boundary::Constant;
  bad("boundary", s, boundary_names);
}
ReachMode parse_mode(std::string_view s) {
  if (s == "set") return ReachMode::Set;
  if (s == "tube") return ReachMode::Tube;
  bad("mode", s, "set|tube");
}
Accuracy parse_accuracy(std::string_view s) {
  if (s == "low") return Accuracy::Low;
  if (s == "medium") return Accuracy::Medium;
  if (s == "high") return Accuracy::High;
  if (s == "very_high") return Accuracy::VeryHigh;
  bad("accuracy", s, "low|medium|high|very_high");
}

}  // namespace hjzones
