#include "hjzones/value_margin.hpp"

#include <fmt/format.h>

namespace hjzones {

std::string ValueMargin::describe() const {
  if (per_clearance == 0) return fmt::format("{:.2f} m", uniform);
  return fmt::format("{:.2f} m + {:.3g} c", uniform, per_clearance);
}

}  // namespace hjzones
