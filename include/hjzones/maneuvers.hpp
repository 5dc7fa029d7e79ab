// The maneuvers hjzones knows: one list, from which scenario parsing by name, the names in
// messages and help texts, and every dispatch (std::visit) follow. A maneuver is added by its
// header under maneuvers/ and one entry here (maneuver.hpp says what it declares).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "hjzones/maneuvers/emergency_stop.hpp"
#include "hjzones/maneuvers/lane_change.hpp"
#include "hjzones/maneuvers/turn.hpp"

namespace hjzones {

using ManeuverSpec = std::variant<maneuvers::LaneChange, maneuvers::Turn, maneuvers::EmergencyStop>;

// The maneuver's spelling in scenario files ("lane_change").
inline std::string_view maneuver_name(const ManeuverSpec& m) {
  return std::visit([](const auto& x) { return std::decay_t<decltype(x)>::name; }, m);
}
inline std::string_view maneuver_title(const ManeuverSpec& m) {
  return std::visit([](const auto& x) { return std::decay_t<decltype(x)>::title; }, m);
}

// The maneuver named `name` with its default parameters, or nothing.
inline std::optional<ManeuverSpec> make_maneuver(std::string_view name) {
  std::optional<ManeuverSpec> out;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((std::variant_alternative_t<I, ManeuverSpec>::name == name
          ? void(out.emplace(std::in_place_index<I>))
          : void()),
     ...);
  }
  (std::make_index_sequence<std::variant_size_v<ManeuverSpec>>());
  return out;
}

// "\"lane_change\", \"turn\" or \"emergency_stop\"", for messages.
inline std::string maneuver_choices() {
  std::string s;
  constexpr std::size_t n = std::variant_size_v<ManeuverSpec>;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((s += (I == 0       ? ""
            : I + 1 == n ? " or "
                         : ", ") +
           ("\"" + std::string(std::variant_alternative_t<I, ManeuverSpec>::name) + "\"")),
     ...);
  }
  (std::make_index_sequence<n>());
  return s;
}

// Names of the joint axes of a maneuver, in grid order.
inline std::vector<std::string> joint_axis_names(const ManeuverSpec& m) {
  return std::visit(
      [](const auto& x) {
        std::vector<std::string> names;
        for (const AxisDefault& a : std::decay_t<decltype(x)>::axes) names.emplace_back(a.name);
        return names;
      },
      m);
}

// The joint axes that the maneuver's start fixes at 0: the ego's axes other than its speed (psi_E;
// and y_E in the lane frame). The verification protocol starts its trials there, and the volume
// table reports the zone's start slice there.
inline std::vector<int> start_axes(const ManeuverSpec& m) {
  return std::visit(
      [](const auto& x) {
        using M = std::decay_t<decltype(x)>;
        std::vector<int> out;
        for (int k : M::Joint::ego_axes)
          if (M::axes[std::size_t(k)].role == AxisRole::Free) out.push_back(k);
        return out;
      },
      m);
}

// Storage axis k of a zone grid holds joint axis joint_storage_order(m)[k].
inline std::vector<int> joint_storage_order(const ManeuverSpec& m) {
  return std::visit(
      [](const auto& x) {
        const auto& order = std::decay_t<decltype(x)>::Joint::storage_order;
        return std::vector<int>(order.begin(), order.end());
      },
      m);
}

}  // namespace hjzones
