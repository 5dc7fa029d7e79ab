// Strict parsers for the values a user types: every character must belong to the value, numbers
// must be finite, and each error names the argument and the violated constraint. The command
// line parses --at, --points, --lower and --upper with these, so that the library (and its
// fuzz tests) owns the rules.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "hjzones/grid.hpp"

namespace hjzones {

// A finite real number spelled entirely by `text` ("2.5", "-1e-3"; not "0.5abc", "nan",
// "inf", ""). Throws std::invalid_argument "WHAT: 'TEXT' is not a finite number".
double parse_finite_number(std::string_view text, std::string_view what);
// A decimal integer in [lo, hi] spelled entirely by `text`.
long long parse_integer(std::string_view text, std::string_view what, long long lo, long long hi);

// Comma-separated lists of the above ("41,41"); empty items are errors.
std::vector<double> parse_number_list(std::string_view text, std::string_view what);
std::vector<long long> parse_integer_list(std::string_view text, std::string_view what,
                                          long long lo, long long hi);

// The fixed coordinates of a 2D slice through `axes`: `items` are NAME=VALUE strings, one for
// every axis except the plotted `ax` and `ay`. Returns one coordinate per axis (0 for ax, ay).
// Throws std::invalid_argument naming `what` (e.g. "--at") and the item for: an item that is
// not NAME=VALUE, an unknown axis, an axis given twice, a value for a plotted axis, a value that
// is not a finite number, a value outside a non-periodic axis's [lower, upper], an axis left out,
// or plotted axes that are not two different axes of the grid.
std::vector<double> parse_slice_position(const std::vector<Axis>& axes, int ax, int ay,
                                         const std::vector<std::string>& items,
                                         std::string_view what);

}  // namespace hjzones
