// Which joint model a dataset runs on, for the solve (zone_engine.hpp) and the verification
// (verification_engine.hpp) alike: the baseline on the maneuver's `free_joint` where its Model
// has one, everything else on its joint model; and the system the baseline's solve runs on.
#pragma once

#include <array>

#include "hjzones/system.hpp"

namespace hjzones::detail {

// The baseline's joint model: the maneuver's `free_joint` where it has one (the turn: the ego off
// its rail; the lane change and the emergency stop: its heading beyond the box's psi_E range;
// each on a grid whose ego heading axis is periodic), else its joint model.
template <class Model>
struct BaselineModel {
  using type = decltype(Model::joint);
  static constexpr bool free = false;
  static const type& of(const Model& m) { return m.joint; }
};
template <class Model>
requires requires {
  &Model::free_joint;
}
struct BaselineModel<Model> {
  using type = decltype(Model::free_joint);
  static constexpr bool free = true;
  static const type& of(const Model& m) { return m.free_joint; }
};

// The system a joint model's values are solved on: the model itself, or its `Reduced` system
// where it declares one (a model whose value depends on fewer coordinates: the lane frame's free
// ego, lane_frame.hpp), with the reduced coordinates `matrix` z of a joint state z and
// `joint_point`, a joint state with given reduced coordinates.
template <class Joint>
struct Reduction {
  using type = Joint;
  static constexpr int N = Joint::dimension;
  static constexpr std::array<std::array<int, N>, N> matrix = [] {
    std::array<std::array<int, N>, N> m{};
    for (int k = 0; k < N; ++k) m[k][k] = 1;
    return m;
  }();
  static const type& system(const Joint& j) { return j; }
  template <class T>
  static const Point<T, N>& joint_point(const Point<T, N>& p) {
    return p;
  }
};
template <class Joint>
requires requires {
  typename Joint::Reduced;
}
struct Reduction<Joint> {
  using type = typename Joint::Reduced;
  static constexpr auto matrix = Joint::reduction;
  static type system(const Joint& j) { return j.reduced(); }
  template <class T>
  static Point<T, Joint::dimension> joint_point(const Point<T, type::dimension>& p) {
    return Joint::joint_point(p);
  }
};

}  // namespace hjzones::detail
