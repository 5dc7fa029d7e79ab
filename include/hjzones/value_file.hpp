// HDF5 value files: one or more float32 arrays on a grid plus axes, time and string metadata.
// The layout is documented in docs/file-format.md so that files can be read without this code.
#pragma once

#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hjzones/grid.hpp"

namespace hjzones {

// What a value file holds besides the big arrays.
struct ValueFileContents {
  std::vector<Axis> axes;  // rank 1..7, first axis slowest
  double time = 0.0;       // time-to-go s of the value function (seconds)
  // Free-form string metadata (scheme, rk, cfl, program_version, scenario text, ...).
  std::map<std::string, std::string> attributes;
  // Names of the float datasets present ("value", "baseline", ...), sorted by name; filled by
  // read_value_file_header and ignored by write_value_file.
  std::vector<std::string> datasets;
};

// Root-group attribute names used by the format; `attributes` must not use them.
const std::vector<std::string>& reserved_value_file_attributes();

// Writes `path` with one float32 dataset per entry of `arrays` (name -> values; each holds
// point_count(header.axes) values, row-major, first axis slowest). Double input is rounded to
// float32. The file is written to `path + ".tmp"` and renamed onto `path` only after it was written
// and closed completely, so `path` is either the old file or the complete new one.
// Throws std::invalid_argument (before touching the disk) for invalid axes or time, an array of the
// wrong size, no arrays, empty/duplicate/invalid dataset names, attribute names that are empty
// or reserved, or a `path` that check_output_file refuses (a directory, a device, a missing
// directory); throws std::runtime_error naming the path and the failed step for I/O failures,
// after removing the temporary file. Calls are serialised by a mutex inside this module.
void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<std::pair<std::string, std::span<const float>>>& arrays);
void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<std::pair<std::string, std::span<const double>>>& arrays);

// Reads axes, time, attributes (scalar string attributes other than the reserved ones) and the list
// of float datasets, checking that every float dataset has the shape given by the axes. Throws
// std::runtime_error naming the file and the missing or invalid attribute or dataset.
ValueFileContents read_value_file_header(const std::string& path);

// Reads one dataset as float (converting from whatever float type is stored) after checking its
// shape against the header's axes. Throws std::runtime_error naming the file and the dataset.
std::vector<float> read_value_dataset(const std::string& path, const std::string& dataset);

}  // namespace hjzones
