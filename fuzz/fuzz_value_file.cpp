// libFuzzer target: the HDF5 value-file reader (read_value_file_header, read_value_dataset) on
// arbitrary bytes, written to a temporary file per process. Errors are exceptions derived from
// std::exception (std::runtime_error naming the file and the attribute or dataset); anything else
// is a bug: a crash, a sanitizer report, a hang, an exception of another type, a header or dataset
// that breaks the postconditions checked below, or an HDF5 object left open.
//
// HDF5 itself (the Debian library) is not instrumented: coverage guides the fuzzer through
// hjzones' reader only, and a memory error inside HDF5 shows only when it crashes or goes through
// an intercepted function (memcpy, malloc, ...).
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "hjzones/value_file.hpp"

namespace {

// Datasets of more points than this are not read (a tiny file can claim a huge grid).
constexpr std::int64_t kMaxPoints = std::int64_t{1} << 20;

// HJZONES_FUZZ_VERBOSE=1: print why each input was refused (for reading a corpus, not fuzzing).
void refused(const std::exception& e) {
  static const bool verbose = std::getenv("HJZONES_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s: refused: %s\n", "fuzz_value_file", e.what());
}

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_value_file: postcondition violated: %s\n", what);
  std::abort();
}

const std::string& input_path() {
  static const std::string path =
      (std::filesystem::temp_directory_path() /
       ("hjzones_fuzz_value_file_" + std::to_string(::getpid()) + ".h5"))
          .string();
  return path;
}

void remove_input() {
  std::error_code ignored;
  std::filesystem::remove(input_path(), ignored);
}

void write_input(const std::uint8_t* data, std::size_t size) {
  std::ofstream out(input_path(), std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz_value_file: cannot write %s\n", input_path().c_str());
    std::abort();
  }
}

void check_all_closed(const char* after) {
  const ssize_t open = H5Fget_obj_count(static_cast<hid_t>(H5F_OBJ_ALL), H5F_OBJ_ALL);
  if (open == 0) return;
  std::fprintf(stderr, "fuzz_value_file: %zd HDF5 object(s) left open after %s\n", open, after);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  input_path();  // constructed first, so destroyed after remove_input ran at exit
  std::atexit(remove_input);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  write_input(data, size);
  const std::string& path = input_path();
  hjzones::ValueFileContents header;
  try {
    header = hjzones::read_value_file_header(path);
  } catch (const std::exception& e) {
    refused(e);
    check_all_closed("a failed read_value_file_header");
    return 0;  // the expected outcome for a bad file
  }
  check_all_closed("read_value_file_header");
  require(!header.axes.empty() && header.axes.size() <= 7, "the header has rank 1..7");
  require(!header.datasets.empty(), "the header lists at least one dataset");
  require(std::is_sorted(header.datasets.begin(), header.datasets.end()),
          "the header lists the datasets sorted by name");
  try {
    hjzones::validate_axes(header.axes, path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_value_file: the header's axes are invalid: %s\n", e.what());
    std::abort();
  }
  const std::int64_t points = hjzones::point_count(header.axes);
  if (points > kMaxPoints) return 0;
  for (const std::string& name : header.datasets) {
    try {
      const std::vector<float> values = hjzones::read_value_dataset(path, name);
      require(static_cast<std::int64_t>(values.size()) == points,
              "read_value_dataset returns one value per grid point");
    } catch (const std::exception& e) {
      refused(e);  // e.g. a dataset whose data (not its header) is damaged
    }
    check_all_closed("read_value_dataset");
  }
  return 0;
}
