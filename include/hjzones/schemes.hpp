// The list of spatial schemes: the one place that names them all. Parsing, spellings, the
// allowed-values string, ghost widths and the solver's dispatch are generated from it. Adding a
// scheme: its header in schemes/ (a struct like schemes/eno2.hpp), its enumerator in
// SpatialScheme and its entry here (docs/solver.md, "Adding a scheme").
//
// Every scheme struct S provides
//   static constexpr SpatialScheme id; static constexpr std::string_view name;
//   static constexpr int ghost_width;                       // g, the stencil half-width
//   static constexpr std::array<double, 3> largest_cfl;     // per RK order 1..3; 0: unstable
//   derivatives_on_line(lines, n, inv_h, dm, dp)            // the solver's line kernel
//   derivatives_at_point(v, h) -> (Dm, Dp)                  // the reference solver's formula
// The line kernel reads `lines[j]`, the values of the line displaced by (j - g) nodes along the
// axis being differentiated, j = 0..2g: lines[j][i] = u_{i + j - g}. The same kernel serves the
// contiguous axis (lines[j] = extended_line + j) and the slow axes (neighbouring lines), so its
// loop over i is unit-stride and vectorisable. The point kernel takes v[o + g] = u_{i+o}.
//
// largest_cfl is measured, not derived: up to it, linear advection of a cone, a step and a sine
// (1D, periodic, 100 nodes, 100 periods, the Godunov flux, no bounded clamp) stays within its
// initial range; a pair that leaves it at every CFL has 0 (tests/stability_test.cpp checks 40
// periods).
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>

#include "hjzones/schemes/eno2.hpp"
#include "hjzones/schemes/upwind1.hpp"
#include "hjzones/schemes/weno5.hpp"
#include "hjzones/solver_options.hpp"

namespace hjzones {

template <class... Schemes>
struct SchemeList {
  static constexpr std::size_t size = sizeof...(Schemes);
  static constexpr std::array<SpatialScheme, size> ids = {Schemes::id...};
  static constexpr std::array<std::string_view, size> names = {Schemes::name...};

  // Calls f.template operator()<S>() for every scheme S, in the list's order.
  template <class F>
  static void for_each(F&& f) {
    (f.template operator()<Schemes>(), ...);
  }

  // Returns f.template operator()<S>() for the scheme S whose id is `s`; throws
  // std::invalid_argument for a value that names no scheme (never falls back on one).
  template <class F>
  static decltype(auto) dispatch(SpatialScheme s, F&& f) {
    using Result =
        decltype(f.template operator()<std::tuple_element_t<0, std::tuple<Schemes...>>>());
    return dispatch_from<Result, Schemes...>(s, f);
  }

 private:
  template <class Result, class S, class... Rest, class F>
  static Result dispatch_from(SpatialScheme s, F& f) {
    if (s == S::id) return f.template operator()<S>();
    if constexpr (sizeof...(Rest) > 0)
      return dispatch_from<Result, Rest...>(s, f);
    else
      throw std::invalid_argument("scheme = " + std::to_string(int(s)) + " is not one of " +
                                  std::string(scheme_names()));
  }
};

using Schemes = SchemeList<schemes::Upwind1, schemes::ENO2, schemes::WENO5>;

// The list holds every enumerator of SpatialScheme exactly once, in the enum's order.
static_assert(Schemes::size == std::size_t(SpatialScheme::Count),
              "every SpatialScheme needs its entry in the Schemes list (schemes.hpp)");
static_assert(
    [] {
      for (std::size_t i = 0; i < Schemes::size; ++i)
        if (Schemes::ids[i] != SpatialScheme(i)) return false;
      return true;
    }(),
    "the Schemes list must follow the order of the SpatialScheme enumerators");

// The solver's dispatch point: f.template operator()<S>() for the scheme struct S of `s`.
template <class F>
decltype(auto) with_scheme(SpatialScheme s, F&& f) {
  return Schemes::dispatch(s, f);
}

}  // namespace hjzones
