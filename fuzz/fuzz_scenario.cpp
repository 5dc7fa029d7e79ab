// libFuzzer target: hjzones::parse_scenario (toml++ parsing, defaults, validation) on arbitrary
// text. Errors are exceptions derived from std::exception (std::invalid_argument naming the file,
// line and key); anything else is a bug: a crash, a sanitizer report, a hang, an exception of
// another type, or a returned scenario that breaks the postconditions checked below.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "hjzones/scenario.hpp"

namespace {

// HJZONES_FUZZ_VERBOSE=1: print why each input was refused (for reading a corpus, not fuzzing).
void refused(const std::exception& e) {
  static const bool verbose = std::getenv("HJZONES_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s: refused: %s\n", "fuzz_scenario", e.what());
}

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_scenario: postcondition violated: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hjzones::Scenario s;
  try {
    s = hjzones::parse_scenario(text, "fuzz.toml");
  } catch (const std::exception& e) {
    refused(e);
    return 0;  // the expected outcome for bad input (the messages are checked in tests/)
  }
  require(s.text == text && s.source == "fuzz.toml", "the scenario keeps its text and source");
  require(s.axes.size() == hjzones::joint_axis_names(s.maneuver).size(),
          "one axis per joint-model dimension");
  try {
    s.validate();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_scenario: a parsed scenario fails validate(): %s\n", e.what());
    std::abort();
  }
  return 0;
}
