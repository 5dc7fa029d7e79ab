// The documentation's Python snippets, run by the tests as a user would run them.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace hjzones::test_fixtures {

// True if /usr/bin/python3 imports h5py (the snippets' tests skip otherwise).
inline bool python_with_h5py() {
  return std::filesystem::exists("/usr/bin/python3") &&
         std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") == 0;
}

// The body of the fenced Python block of `doc` whose first line starts with `first_line` (that
// line included); empty if there is none.
inline std::string python_snippet(const std::string& doc, const std::string& first_line) {
  std::ifstream in(doc);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::size_t begin = text.find("```python\n" + first_line);
  if (begin == std::string::npos) return {};
  const std::size_t code = text.find('\n', begin) + 1;
  const std::size_t end = text.find("```", code);
  return end == std::string::npos ? std::string() : text.substr(code, end - code);
}

// Runs `script` (written to `script_path`) with /usr/bin/python3 and `argument`; its standard
// output and error.
inline std::string run_python(const std::string& script, const std::string& script_path,
                              const std::string& argument) {
  std::ofstream(script_path) << script;
  std::string out;
  FILE* pipe =
      ::popen(("/usr/bin/python3 '" + script_path + "' '" + argument + "' 2>&1").c_str(), "r");
  if (!pipe) return "popen failed";
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  ::pclose(pipe);
  return out;
}

}  // namespace hjzones::test_fixtures
