// libFuzzer target: the strict argument parsers of hjzones/arguments.hpp on arbitrary text.
// Every parser either throws std::invalid_argument or returns a value that satisfies its
// documented postconditions (checked below; a violation aborts). Any other outcome (a crash, a
// sanitizer report, a hang, another exception type) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hjzones/arguments.hpp"

namespace {

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_arguments: postcondition violated: %s\n", what);
  std::abort();
}

std::vector<std::string> split(std::string_view text, char separator) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    items.emplace_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return items;
    start = end + 1;
  }
}

// x and y non-periodic (y does not contain 0), z non-periodic, theta periodic.
const std::vector<hjzones::Axis>& slice_axes() {
  static const std::vector<hjzones::Axis> axes = {
      {"x", "m", -1.0, 1.0, 11, false},
      {"y", "m", 1.0, 5.0, 9, false},
      {"z", "m", -2.5, 2.5, 6, false},
      {"theta", "rad", -std::numbers::pi, std::numbers::pi, 8, true},
  };
  return axes;
}

void check_integer(std::string_view text, long long lo, long long hi) {
  try {
    const long long v = hjzones::parse_integer(text, "fuzz", lo, hi);
    require(v >= lo && v <= hi, "parse_integer returns a value in [lo, hi]");
  } catch (const std::invalid_argument&) {
  }
}

void check_slice(const std::vector<std::string>& items, int ax, int ay) {
  const std::vector<hjzones::Axis>& axes = slice_axes();
  try {
    const std::vector<double> at = hjzones::parse_slice_position(axes, ax, ay, items, "--at");
    require(ax != ay, "parse_slice_position rejects a slice whose plotted axes are the same");
    require(at.size() == axes.size(), "parse_slice_position returns one coordinate per axis");
    for (std::size_t k = 0; k < axes.size(); ++k) {
      require(std::isfinite(at[k]), "parse_slice_position returns finite coordinates");
      if (int(k) == ax || int(k) == ay) {
        require(at[k] == 0.0, "parse_slice_position returns 0 for the plotted axes");
      } else if (!axes[k].periodic) {
        require(at[k] >= axes[k].lower && at[k] <= axes[k].upper,
                "parse_slice_position returns coordinates inside a non-periodic axis");
      }
    }
    // One item per fixed axis: every other axis was named exactly once.
    require(items.size() == axes.size() - 2, "parse_slice_position takes one item per fixed axis");
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::size_t items = split(text, ',').size();

  try {
    const double v = hjzones::parse_finite_number(text, "fuzz");
    require(std::isfinite(v), "parse_finite_number returns a finite number");
  } catch (const std::invalid_argument&) {
  }
  constexpr long long min = std::numeric_limits<long long>::min();
  constexpr long long max = std::numeric_limits<long long>::max();
  check_integer(text, min, max);
  check_integer(text, -1000, 1000);
  check_integer(text, 3, std::numeric_limits<int>::max());  // grid points
  check_integer(text, 5, 4);                                // an empty range: always an error

  try {
    const std::vector<double> v = hjzones::parse_number_list(text, "fuzz");
    require(v.size() == items, "parse_number_list returns one number per item");
    for (double x : v) require(std::isfinite(x), "parse_number_list returns finite numbers");
  } catch (const std::invalid_argument&) {
  }
  try {
    const std::vector<long long> v = hjzones::parse_integer_list(text, "fuzz", -7, 1 << 20);
    require(v.size() == items, "parse_integer_list returns one integer per item");
    for (long long x : v) require(x >= -7 && x <= (1 << 20), "parse_integer_list stays in range");
  } catch (const std::invalid_argument&) {
  }

  const std::vector<std::string> slice_items = split(text, ',');
  check_slice(slice_items, 0, 1);  // fixes z and theta (periodic)
  check_slice(slice_items, 3, 2);  // fixes x and y
  check_slice(slice_items, 1, 1);  // not two different axes: always an error
  return 0;
}
