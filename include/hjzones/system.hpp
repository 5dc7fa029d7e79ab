// What a user writes to define a system: one small type with a closed-form Hamiltonian.
//
// A system `S` provides
//   static constexpr int dimension;                       // state dimension N
//   template <class T> T hamiltonian(const Point<T, N>& x, const std::array<T, N>& p) const;
//       // H(x, p) = opt_u opt_d p . f(x, u, d), the optimisation over the inputs done in
//       // closed form (min for a minimising player, max for a maximising one)
//   template <class T> std::array<T, N> partial_bounds(const Point<T, N>& x) const;
//       // b_i(x) >= max_p |dH/dp_i(x, p)|, e.g. max over the inputs of |f_i(x, u, d)|;
//       // used as the Lax-Friedrichs dissipation alpha_i and for the CFL step
// and may provide `optimal_inputs(x, p)` returning the maximising/minimising inputs.
// A separable system (every player minimises, each axis' rate ranges over an interval of its
// own) also provides
//   template <class T> std::array<RateRange<T>, N> rate_ranges(const Point<T, N>& x) const;
//       // [lo_i, hi_i] = the range of f_i(x, u) over the admissible inputs, so that
//       // H(x, p) = sum_i min(lo_i p_i, hi_i p_i); the Godunov flux (godunov.hpp) needs it
// See include/hjzones/systems/ for examples to copy.
#pragma once

#include <array>
#include <concepts>

namespace hjzones {

// Coordinates of one grid point with sin and cos of each coordinate, read from per-axis tables
// so that a Hamiltonian never evaluates a trigonometric function per point.
template <class T, int N>
struct Point {
  std::array<T, N> x;
  std::array<T, N> sin;
  std::array<T, N> cos;
};

// Whether a player (an input of the system) minimises or maximises the value.
enum class Objective { Minimise, Maximise };

// The optimum of c * u over |u| <= bound: -bound |c| when minimising, +bound |c| when maximising.
template <class T>
inline T optimise_bounded(Objective o, T c, T bound) {
  const T m = bound * (c < T(0) ? -c : c);
  return o == Objective::Minimise ? -m : m;
}

// The range of one axis' rate f_i(x, u) over the admissible inputs, lo <= hi.
template <class T>
struct RateRange {
  T lo;
  T hi;
};

template <class S, class T>
concept System = requires(const S& s, const Point<T, S::dimension>& x,
                          const std::array<T, S::dimension>& p) {
  { S::dimension } -> std::convertible_to<int>;
  { s.template hamiltonian<T>(x, p) } -> std::same_as<T>;
  { s.template partial_bounds<T>(x) } -> std::same_as<std::array<T, S::dimension>>;
};

template <class S, class T>
concept SeparableSystem = System<S, T> && requires(const S& s, const Point<T, S::dimension>& x) {
  { s.template rate_ranges<T>(x) } -> std::same_as<std::array<RateRange<T>, S::dimension>>;
};

}  // namespace hjzones
