#include "hjzones/value_margin.hpp"

#include <cmath>

#include <fmt/format.h>

namespace hjzones {

std::string ValueMargin::describe() const {
  if (per_clearance == 0) return fmt::format("{:.2f} m", uniform);
  return fmt::format("{:.2f} m + {:.3g} c", uniform, per_clearance);
}

bool valid_value_margin(const ValueMargin& m) {
  return m.uniform >= 0 && m.uniform <= max_value_margin && m.per_clearance >= 0 &&
         m.per_clearance <= max_margin_per_clearance;
}

}  // namespace hjzones
