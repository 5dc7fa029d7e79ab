#include "hjzones/arguments.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace hjzones {

namespace {

std::vector<std::string_view> split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

// Quoted for messages, with control characters escaped and long input cut.
std::string quoted(std::string_view text) {
  std::string out = "'";
  for (char c : text.substr(0, 64)) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
    else
      out += c;
  }
  return out + (text.size() > 64 ? "...'" : "'");
}

}  // namespace

double parse_finite_number(std::string_view text, std::string_view what) {
  double value = 0;
  const char* end = text.data() + text.size();
  // from_chars takes no leading '+' or spaces, and reads "nan"/"inf", rejected below.
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value))
    throw std::invalid_argument(fmt::format("{}: {} is not a finite number", what, quoted(text)));
  return value;
}

long long parse_integer(std::string_view text, std::string_view what, long long lo, long long hi) {
  long long value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ptr != end || (ec != std::errc() && ec != std::errc::result_out_of_range))
    throw std::invalid_argument(fmt::format("{}: {} is not an integer", what, quoted(text)));
  if (ec == std::errc::result_out_of_range || value < lo || value > hi)
    throw std::invalid_argument(
        fmt::format("{}: {} is outside [{}, {}]", what, quoted(text), lo, hi));
  return value;
}

std::vector<double> parse_number_list(std::string_view text, std::string_view what) {
  std::vector<double> out;
  for (std::string_view item : split(text, ',')) out.push_back(parse_finite_number(item, what));
  return out;
}

std::vector<long long> parse_integer_list(std::string_view text, std::string_view what,
                                          long long lo, long long hi) {
  std::vector<long long> out;
  for (std::string_view item : split(text, ',')) out.push_back(parse_integer(item, what, lo, hi));
  return out;
}

std::vector<double> parse_slice_position(const std::vector<Axis>& axes, int ax, int ay,
                                         const std::vector<std::string>& items,
                                         std::string_view what) {
  const int n = int(axes.size());
  if (ax < 0 || ay < 0 || ax >= n || ay >= n || ax == ay)
    throw std::invalid_argument(
        fmt::format("{}: a slice needs two different axes of the grid", what));
  std::vector<double> at(axes.size(), 0.0);
  std::vector<bool> given(axes.size(), false);
  for (const std::string& item : items) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument(fmt::format("{}: {} is not NAME=VALUE", what, quoted(item)));
    const std::string name = item.substr(0, eq);
    int k = 0;
    while (k < n && axes[k].name != name) ++k;
    if (k == n) {
      std::string names;
      for (const Axis& a : axes) names += (names.empty() ? "" : ", ") + a.name;
      throw std::invalid_argument(
          fmt::format("{}: no axis named {} (axes: {})", what, quoted(name), names));
    }
    if (k == ax || k == ay)
      throw std::invalid_argument(
          fmt::format("{}: axis '{}' is plotted; give values only for the other axes", what, name));
    if (given[k])
      throw std::invalid_argument(fmt::format("{}: axis '{}' is given twice", what, name));
    const std::string arg = fmt::format("{} {}", what, name);
    at[k] = parse_finite_number(std::string_view(item).substr(eq + 1), arg);
    const Axis& a = axes[k];
    if (!a.periodic && !(at[k] >= a.lower && at[k] <= a.upper))
      throw std::invalid_argument(fmt::format("{}: {} is outside the axis's [{}, {}] {}", arg,
                                              at[k], a.lower, a.upper, a.unit));
    given[k] = true;
  }
  for (int k = 0; k < n; ++k)
    if (k != ax && k != ay && !given[k])
      throw std::invalid_argument(fmt::format(
          "{}: give a value for axis '{}' (a slice fixes every other axis)", what, axes[k].name));
  return at;
}

}  // namespace hjzones
