// The shipped example problems of `hjzones solve`: a system, its default grid, its target and
// horizon. Each is a few lines a user can copy to set up a system of their own. The list at the
// end names them once: the command's help text, its dispatch and its error message come from it.
#pragma once

#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <fmt/format.h>

#include "hjzones/grid.hpp"
#include "hjzones/systems/advection.hpp"
#include "hjzones/systems/air3d.hpp"
#include "hjzones/systems/dubins_car.hpp"
#include "hjzones/systems/single_integrator.hpp"

namespace hjzones::examples {

template <class Sys>
struct Example {
  static constexpr int N = Sys::dimension;
  Sys system;
  std::vector<Axis> axes;
  // The target level function l(x), negative inside the target.
  std::function<double(const std::array<double, N>&)> target;
  double horizon;
  bool tube;  // default mode
};

inline constexpr double pi = std::numbers::pi;

inline Example<systems::Advection<1>> advection1d() {
  return {{{1.0}},
          {{"x", "m", -2, 2, 201, true}},
          [](const std::array<double, 1>& x) { return std::abs(x[0]) - 0.5; },
          1.0,
          false};
}

inline Example<systems::Advection<2>> advection2d() {
  return {{{1.0, 0.5}},
          {{"x", "m", -2, 2, 101, false}, {"y", "m", -2, 2, 101, false}},
          [](const std::array<double, 2>& x) { return std::hypot(x[0], x[1]) - 0.5; },
          1.0,
          false};
}

inline Example<systems::SingleIntegrator> single_integrator() {
  return {{1.0, Objective::Minimise},
          {{"x", "m", -2, 2, 101, false}, {"y", "m", -2, 2, 101, false}},
          [](const std::array<double, 2>& x) { return std::hypot(x[0], x[1]) - 0.5; },
          1.0,
          true};
}

inline Example<systems::DubinsCar> dubins3d() {
  return {{1.0, 1.0, Objective::Minimise},
          {{"x", "m", -4, 4, 81, false},
           {"y", "m", -4, 4, 81, false},
           {"theta", "rad", -pi, pi, 64, true}},
          [](const std::array<double, 3>& x) { return std::hypot(x[0], x[1]) - 1.0; },
          1.0,
          true};
}

// Mitchell's classic set-up: 51^3 grid on [-6, 20] x [-10, 10] x [0, 2 pi), horizon 2.8 s.
inline Example<systems::Air3D> air3d() {
  systems::Air3D sys;
  return {sys,
          {{"x", "m", -6, 20, 51, false},
           {"y", "m", -10, 10, 51, false},
           {"psi", "rad", 0, 2 * pi, 51, true}},
          [sys](const std::array<double, 3>& x) { return sys.target(x[0], x[1]); },
          2.8,
          true};
}

// An example's spelling on the command line and the function that builds it.
template <class Make>
struct Named {
  std::string_view name;
  Make make;
};
template <class Make>
Named(std::string_view, Make) -> Named<Make>;

inline constexpr std::tuple all{Named{"advection1d", &advection1d},
                                Named{"advection2d", &advection2d},
                                Named{"single_integrator", &single_integrator},
                                Named{"dubins3d", &dubins3d}, Named{"air3d", &air3d}};

// "advection1d|advection2d|single_integrator|dubins3d|air3d".
inline std::string names() {
  return std::apply(
      [](const auto&... e) {
        std::string joined;
        ((joined += (joined.empty() ? "" : "|") + std::string(e.name)), ...);
        return joined;
      },
      all);
}

// Returns f(example) for the example called `name`; throws std::invalid_argument listing the
// names when there is none. f returns the same type for every example.
template <class F>
auto with_example(std::string_view name, F&& f) {
  using Result = decltype(f(std::get<0>(all).make()));
  std::optional<Result> result;
  std::apply(
      [&](const auto&... e) { ((e.name == name && (result.emplace(f(e.make())), true)) || ...); },
      all);
  if (!result)
    throw std::invalid_argument(fmt::format("EXAMPLE '{}' is not one of {}", name, names()));
  return std::move(*result);
}

}  // namespace hjzones::examples
