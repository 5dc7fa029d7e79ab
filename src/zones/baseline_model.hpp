// Which joint model a dataset runs on, for the solve (zone_engine.hpp) and the verification
// (verification_engine.hpp) alike: the baseline on the maneuver's `free_joint` where its Model
// has one, everything else on its joint model.
#pragma once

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

}  // namespace hjzones::detail
