// Text output files written whole or not at all, and the comma splitting of the CSV files this
// library writes (no quoting: their fields are numbers and names without commas).
#pragma once

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

namespace hjzones::detail {

// Writes `fill(file)` to path.tmp, then renames it onto path: an existing file is replaced only
// by a complete one.
template <class Fill>
void write_text_atomically(const std::string& path, Fill fill) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open for writing", tmp));
  try {
    fill(f);
  } catch (...) {
    std::fclose(f);
    std::remove(tmp.c_str());
    throw;
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: write failed", tmp));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: cannot rename from {}: {}", path, tmp, ec.message()));
  }
}

// A line's fields; a trailing carriage return (a CRLF file) is not part of the last one.
inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out(1);
  const std::size_t n = !line.empty() && line.back() == '\r' ? line.size() - 1 : line.size();
  for (char c : std::string_view(line).substr(0, n)) {
    if (c == ',')
      out.emplace_back();
    else
      out.back().push_back(c);
  }
  return out;
}

// A number field of row `row` of CSV file `path`, or an error naming the file, row and column.
inline double csv_number(const std::string& path, int row, const std::string& column,
                         const std::string& text) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto res = std::from_chars(text.data(), end, v);
  if (res.ec != std::errc() || res.ptr != end)
    throw std::runtime_error(
        fmt::format("{}:{}: column '{}': not a number: '{}'", path, row, column, text));
  return v;
}

}  // namespace hjzones::detail
