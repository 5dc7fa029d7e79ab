// HDF5 value files: one or more float32 arrays on a grid plus axes, time and string metadata;
// an array may instead be stored quantised, as 8- or 16-bit codes (QuantisedDataset).
// The layout is documented in docs/file-format.md so that files can be read without this code.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hjzones/grid.hpp"
#include "hjzones/slab.hpp"

namespace hjzones {

// What a value file holds besides the big arrays.
struct ValueFileContents {
  std::vector<Axis> axes;  // rank 1..7, first axis slowest
  double time = 0.0;       // time-to-go s of the value function (seconds)
  // Free-form string metadata (scheme, rk, cfl, program_version, scenario text, ...).
  std::map<std::string, std::string> attributes;
  // Names of the other attributes that are not one string (a number, an array), which
  // `attributes` leaves out; filled by read_value_file_header, so that a reader expecting one of
  // them as a string can say so instead of taking it as absent.
  std::vector<std::string> non_string_attributes;
  // Names of the float datasets present ("value", "baseline", ...), sorted by name; filled by
  // read_value_file_header and ignored by write_value_file. Quantised datasets are listed too,
  // and in `quantised_bits` with their code width.
  std::vector<std::string> datasets;
  std::map<std::string, int> quantised_bits;
};

// A dataset stored as unsigned integer codes of `bits` bits (8 or 16) with three float64
// attributes of its own: the value at a node is
//   decode_quantised(offset, step, scale, code) = float32(scale * sinh(offset + step * code)),
// codes evenly spaced in asinh(V / scale): about `scale * step` apart near 0, relatively
// `step` apart far from it, as read_value_dataset returns it (docs/file-format.md, "Quantised
// datasets").
struct QuantisedDataset {
  std::string name;
  int bits = 16;
  double offset = 0, step = 1, scale = 1;  // step > 0, scale > 0
  std::vector<std::uint16_t> codes;
};
inline constexpr const char* quantisation_offset_attribute = "quantisation_offset";
inline constexpr const char* quantisation_step_attribute = "quantisation_step";
inline constexpr const char* quantisation_scale_attribute = "quantisation_scale";
inline double decode_quantised_exact(double offset, double step, double scale, std::uint16_t code) {
  return scale * std::sinh(offset + step * static_cast<double>(code));
}
inline float decode_quantised(double offset, double step, double scale, std::uint16_t code) {
  return static_cast<float>(decode_quantised_exact(offset, step, scale, code));
}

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
// The same, written by every rank of `comm` (slab.hpp) together, each passing its block of every
// dataset (grid.hpp; the ranks' blocks tile the grid, checked): the ranks write
// `path + ".tmp"` one after the other (rank 0 creates it), and the last renames it onto `path`,
// so that no rank holds more than its block. The datasets' chunks then span one node of each axis
// rank 0's block cuts (no chunk is written by two ranks, the ranks' blocks being cut alike); the
// values are those one process writes.
// A failure on any rank throws RanksRefused on all of them, and the temporary is removed. Without
// `comm`, or with one rank, the function above (`block` then the whole grid).
void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<std::pair<std::string, std::span<const float>>>& arrays,
                      const GridBlock& block, SlabComm* comm);
void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<std::pair<std::string, std::span<const double>>>& arrays);
// The same with quantised datasets; also throws std::invalid_argument for bits other than 8 or
// 16, a code wider than them, or an offset, step or scale that is not finite (or a step or
// scale <= 0).
void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<QuantisedDataset>& arrays);

// Reads axes, time, attributes (scalar string attributes other than the reserved ones) and the list
// of float datasets, checking that every float dataset has the shape given by the axes. Throws
// std::runtime_error naming the file and the missing or invalid attribute or dataset.
ValueFileContents read_value_file_header(const std::string& path);

// Reads one dataset as float (converting from whatever float type is stored, decoding a quantised
// one) after checking its shape against the header's axes. Throws std::runtime_error naming the
// file and the dataset.
std::vector<float> read_value_dataset(const std::string& path, const std::string& dataset);

}  // namespace hjzones
