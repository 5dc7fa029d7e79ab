// Text output files written whole or not at all, text input read in bounded lines, and the comma
// splitting of the CSV files this library writes (no quoting: their fields are numbers and names
// without commas).
#pragma once

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

// The lines of a text input (a file, a pipe or a device alike), each at most `max_line` bytes: a
// longer one is refused naming the file and line, so that an input with no line ends (/dev/zero,
// a binary file) cannot grow memory without bound. A trailing carriage return stays in the line.
class TextLines {
 public:
  explicit TextLines(const std::string& path, std::size_t max_line = std::size_t(1) << 20)
      : path_(path), in_(path, std::ios::binary), buffer_(max_line + 1, '\0') {
    if (std::filesystem::is_directory(path))
      throw std::runtime_error(fmt::format("{}: is a directory, not a file", path));
    if (!in_) throw std::runtime_error(fmt::format("{}: cannot open", path));
  }
  // The next line into `line`; false at the end of the input.
  bool next(std::string& line) {
    in_.getline(buffer_.data(), std::streamsize(buffer_.size()));
    const std::size_t n = std::size_t(in_.gcount());
    if (in_.bad()) throw std::runtime_error(fmt::format("{}:{}: read failed", path_, row_ + 1));
    if (in_.fail()) {
      if (in_.eof() && n == 0) return false;
      if (!in_.eof())
        throw std::runtime_error(
            fmt::format("{}:{}: a line longer than {} bytes (is it the text "
                        "file expected?)",
                        path_, row_ + 1, buffer_.size() - 1));
    }
    ++row_;
    line.assign(buffer_.data(), in_.eof() ? n : n - 1);  // the newline was counted, not stored
    return true;
  }
  int row() const { return row_; }  // the number of the line last read, from 1

 private:
  std::string path_;
  std::ifstream in_;
  std::string buffer_;
  int row_ = 0;
};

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
