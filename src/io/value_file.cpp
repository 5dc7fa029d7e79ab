#include "hjzones/value_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "chunk_filters.hpp"
#include "hdf5_support.hpp"
#include "hdf5_write_driver.hpp"
#include "hjzones/output_file.hpp"

namespace hjzones {

namespace {

using namespace h5;

// ---------------------------------------------------------------------------------------------
// Writing

struct ArrayRef {
  const std::string& name;
  const void* data;
  std::size_t size;
  hid_t mem_type, file_type;  // float32 datasets: H5T_IEEE_F32LE; quantised: unsigned integers
  std::size_t element_bytes;  // in the file
  const QuantisedDataset* quantised = nullptr;  // its offset and step, written as attributes
};

void validate_for_write(const std::string& path, const ValueFileContents& header,
                        const std::vector<ArrayRef>& arrays, const GridBlock& block) {
  validate_axes(header.axes, path);
  if (!std::isfinite(header.time))
    throw std::invalid_argument(fmt::format("{}: time ({}) must be finite", path, header.time));
  for (const auto& [name, value] : header.attributes) {
    if (name.empty()) throw std::invalid_argument(path + ": attribute names must not be empty");
    if (reserved_set().count(name) != 0)
      throw std::invalid_argument(
          fmt::format("{}: attribute name '{}' is reserved by the value-file format", path, name));
    if (name.find('\0') != std::string::npos || value.find('\0') != std::string::npos)
      throw std::invalid_argument(
          fmt::format("{}: attribute '{}' contains a NUL character", path, name));
  }
  if (arrays.empty()) throw std::invalid_argument(path + ": at least one array is required");
  block.validate(header.axes, path);
  const std::int64_t expected = block.points(header.axes);
  std::set<std::string> seen;
  for (const ArrayRef& a : arrays) {
    if (a.name.empty()) throw std::invalid_argument(path + ": dataset names must not be empty");
    if (a.name == "." || a.name.find_first_of(std::string("/\0", 2)) != std::string::npos)
      throw std::invalid_argument(
          fmt::format("{}: dataset name '{}' must not be '.' or contain '/'", path, a.name));
    if (!seen.insert(a.name).second)
      throw std::invalid_argument(fmt::format("{}: dataset '{}' given twice", path, a.name));
    if (static_cast<std::int64_t>(a.size) != expected)
      throw std::invalid_argument(
          fmt::format("{}: dataset '{}' has {} values, expected {} (= point count of the {})", path,
                      a.name, a.size, expected, block.is_whole(header.axes) ? "axes" : "block"));
  }
}

void write_attribute(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                     hid_t space, const void* buffer, const std::string& path) {
  Handle attr(check(H5Acreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                    fmt::format("{}: cannot create attribute '{}'", path, name)),
              H5Aclose);
  check_status(H5Awrite(attr.get(), mem_type, buffer),
               fmt::format("{}: cannot write attribute '{}'", path, name));
  check_status(attr.close(), fmt::format("{}: cannot close attribute '{}'", path, name));
}

Handle make_space(std::size_t count, bool scalar, const std::string& path) {
  if (scalar) return Handle(check(H5Screate(H5S_SCALAR), path + ": H5Screate failed"), H5Sclose);
  const hsize_t dims[1] = {count};
  return Handle(check(H5Screate_simple(1, dims, nullptr), path + ": H5Screate_simple failed"),
                H5Sclose);
}

Handle utf8_string_type(const std::string& path) {
  Handle type(check(H5Tcopy(H5T_C_S1), path + ": H5Tcopy failed"), H5Tclose);
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), path + ": H5Tset_size failed");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), path + ": H5Tset_cset failed");
  return type;
}

void write_strings(hid_t loc, const std::string& name, const std::vector<std::string>& values,
                   bool scalar, const std::string& path) {
  std::vector<const char*> pointers;
  for (const std::string& v : values) pointers.push_back(v.c_str());
  Handle type = utf8_string_type(path);
  Handle space = make_space(values.size(), scalar, path);
  write_attribute(loc, name, type.get(), type.get(), space.get(), pointers.data(), path);
}

template <typename T>
void write_numbers(hid_t loc, const std::string& name, const std::vector<T>& values, bool scalar,
                   hid_t file_type, hid_t mem_type, const std::string& path) {
  Handle space = make_space(values.size(), scalar, path);
  write_attribute(loc, name, file_type, mem_type, space.get(), values.data(), path);
}

bool deflate_available() {
  if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) return false;
  unsigned int config = 0;
  if (H5Zget_filter_info(H5Z_FILTER_DEFLATE, &config) < 0) return false;
  return (config & H5Z_FILTER_CONFIG_ENCODE_ENABLED) != 0;
}

// Chunks of at most ~kChunkBytes: the fast axes are kept whole as long as they fit, the first
// axis that does not fit is cut, and the slower ones get chunk length 1. The axes `one_node`
// marks (none: empty) get chunk length 1 too: a file written in blocks cut along them, so that no
// chunk is written twice (a compressed chunk rewritten takes new space in the file).
std::vector<hsize_t> chunk_dims(const std::vector<hsize_t>& dims, hsize_t element_bytes,
                                const std::vector<bool>& one_node) {
  const hsize_t budget = std::max<hsize_t>(1, kChunkBytes / element_bytes);
  std::vector<hsize_t> chunk(dims.size(), 1);
  hsize_t product = 1;
  for (std::size_t k = dims.size(); k-- > 0;) {
    if (k < one_node.size() && one_node[k]) continue;
    chunk[k] = std::min(dims[k], std::max<hsize_t>(1, budget / product));
    product *= chunk[k];
    if (chunk[k] < dims[k]) break;
  }
  return chunk;
}

// Throws for an I/O error the driver recorded (the first one, which caused the rest), else checks
// `status` as check_status does.
void check_io(herr_t status, const std::string& what, const WriteErrors& errors) {
  if (errors.failed()) {
    H5Eclear2(H5E_DEFAULT);
    throw std::runtime_error(fmt::format("{}: {}", what, errors.message()));
  }
  check_status(status, what);
}

// Whether `block` is the whole of a dataset of shape `dims`.
bool block_is_whole(const std::vector<hsize_t>& dims, const GridBlock& block) {
  for (std::size_t k = 0; k < dims.size(); ++k)
    if (hsize_t(block.end[k] - block.begin[k]) != dims[k]) return false;
  return true;
}

// Writes `array`, the block's values, into its part of dataset `dset` of shape `dims`.
void write_block(hid_t dset, const std::vector<hsize_t>& dims, const ArrayRef& array,
                 const GridBlock& block, const std::string& what, const WriteErrors& errors) {
  if (block_is_whole(dims, block)) {
    check_io(H5Dwrite(dset, array.mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, array.data),
             what + ": cannot write data", errors);
    return;
  }
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  for (std::size_t k = 0; k < dims.size(); ++k)
    start[k] = hsize_t(block.begin[k]), count[k] = hsize_t(block.end[k] - block.begin[k]);
  Handle file_space(check(H5Dget_space(dset), what + ": H5Dget_space failed"), H5Sclose);
  check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr,
                                   count.data(), nullptr),
               what + ": cannot select the block");
  Handle memory_space(check(H5Screate_simple(int(count.size()), count.data(), nullptr),
                            what + ": cannot create the block's dataspace"),
                      H5Sclose);
  check_io(
      H5Dwrite(dset, array.mem_type, memory_space.get(), file_space.get(), H5P_DEFAULT, array.data),
      what + ": cannot write data", errors);
}

void write_dataset(hid_t file, const std::vector<hsize_t>& dims, const ArrayRef& array,
                   const GridBlock& block, bool in_blocks, const std::string& path,
                   const WriteErrors& errors) {
  const std::string what = fmt::format("{}: dataset '{}'", path, array.name);
  Handle space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                     what + ": cannot create dataspace"),
               H5Sclose);
  Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), what + ": H5Pcreate failed"), H5Pclose);
  std::vector<bool> cut(dims.size(), false);
  for (std::size_t k = 0; k < dims.size() && in_blocks; ++k)
    cut[k] = hsize_t(block.end[k] - block.begin[k]) != dims[k];
  const std::vector<hsize_t> chunk = chunk_dims(dims, array.element_bytes, cut);
  check_status(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
               what + ": cannot set chunking");
  // Byte shuffle before deflate: on a 50 M-point zone, 143 MB instead of 178 MB, and faster.
  const bool deflate = deflate_available();
  if (deflate) {
    check_status(H5Pset_shuffle(dcpl.get()), what + ": cannot set shuffle");
    check_status(H5Pset_deflate(dcpl.get(), 1), what + ": cannot set deflate");
  }
  // Last in the pipeline, so checked first on read: a damaged chunk fails to read ("data error
  // detected by Fletcher32 checksum") instead of decompressing to wrong values.
  check_status(H5Pset_fletcher32(dcpl.get()), what + ": cannot set the Fletcher32 checksum");
  check_status(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), what + ": H5Pset_fill_time");
  Handle dset(check(H5Dcreate2(file, array.name.c_str(), array.file_type, space.get(), H5P_DEFAULT,
                               dcpl.get(), H5P_DEFAULT),
                    what + ": cannot create dataset"),
              H5Dclose);
  // The whole dataset at once: its chunks filtered by all threads (chunk_filters.hpp), HDF5's
  // own filters otherwise (a rank's block, a type to convert).
  if (block_is_whole(dims, block) && chunks_are_contiguous(dims, chunk) &&
      H5Tequal(array.mem_type, array.file_type) > 0)
    check_io(
        write_filtered_chunks(dset.get(), dims, chunk, array.data, array.element_bytes, deflate),
        what + ": cannot write data", errors);
  else
    write_block(dset.get(), dims, array, block, what, errors);
  if (const QuantisedDataset* q = array.quantised) {
    write_numbers(dset.get(), quantisation_offset_attribute, std::vector<double>{q->offset}, true,
                  H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, what);
    write_numbers(dset.get(), quantisation_step_attribute, std::vector<double>{q->step}, true,
                  H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, what);
    write_numbers(dset.get(), quantisation_scale_attribute, std::vector<double>{q->scale}, true,
                  H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, what);
  }
  check_io(dset.close(), what + ": cannot close dataset", errors);
}

std::vector<hsize_t> dims_of(const std::vector<Axis>& axes) {
  std::vector<hsize_t> dims;
  for (const Axis& a : axes) dims.push_back(static_cast<hsize_t>(a.points));
  return dims;
}

// Creates the file at `file_path` with every dataset, writes the arrays' block of them (the whole
// grid, or the first of the blocks `in_blocks`) and closes it. The file goes through the
// error-latching driver (see hdf5_write_driver.hpp): on any error, the file handle's destructor
// closes it without crashing, and the caller deletes it.
void write_hdf5(const std::string& file_path, const ValueFileContents& header,
                const std::vector<ArrayRef>& arrays, const GridBlock& block, bool in_blocks) {
  const std::string& p = file_path;
  WriteErrors errors;
  Handle fapl = error_latching_fapl(errors, p);
  const hid_t created = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
  if (created < 0) check_io(-1, p + ": cannot create file", errors);
  Handle file(created, H5Fclose);
  const hid_t f = file.get();
  const std::size_t rank = header.axes.size();
  std::vector<std::string> names, units;
  std::vector<double> lower, upper;
  std::vector<std::int64_t> points;
  std::vector<std::uint8_t> periodic;
  const std::vector<hsize_t> dims = dims_of(header.axes);
  for (const Axis& a : header.axes) {
    names.push_back(a.name);
    units.push_back(a.unit);
    lower.push_back(a.lower);
    upper.push_back(a.upper);
    points.push_back(a.points);
    periodic.push_back(a.periodic ? 1 : 0);
  }
  write_strings(f, "format", {kFormat}, true, p);
  write_numbers(f, "format_version", std::vector<std::int64_t>{kFormatVersion}, true, H5T_STD_I64LE,
                H5T_NATIVE_INT64, p);
  write_numbers(f, "rank", std::vector<std::int64_t>{static_cast<std::int64_t>(rank)}, true,
                H5T_STD_I64LE, H5T_NATIVE_INT64, p);
  write_strings(f, "axis_names", names, false, p);
  write_strings(f, "axis_units", units, false, p);
  write_numbers(f, "lower", lower, false, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, p);
  write_numbers(f, "upper", upper, false, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, p);
  write_numbers(f, "points", points, false, H5T_STD_I64LE, H5T_NATIVE_INT64, p);
  write_numbers(f, "periodic", periodic, false, H5T_STD_U8LE, H5T_NATIVE_UINT8, p);
  write_numbers(f, "time", std::vector<double>{header.time}, true, H5T_IEEE_F64LE,
                H5T_NATIVE_DOUBLE, p);
  for (const auto& [name, value] : header.attributes) write_strings(f, name, {value}, true, p);
  for (const ArrayRef& a : arrays) write_dataset(f, dims, a, block, in_blocks, p, errors);
  check_io(file.close(), p + ": cannot close file", errors);
}

// Writes the arrays' block into the datasets of the file write_hdf5 created, and closes it.
void write_hdf5_block(const std::string& file_path, const ValueFileContents& header,
                      const std::vector<ArrayRef>& arrays, const GridBlock& block) {
  const std::string& p = file_path;
  WriteErrors errors;
  Handle fapl = error_latching_fapl(errors, p);
  const hid_t opened = H5Fopen(p.c_str(), H5F_ACC_RDWR, fapl.get());
  if (opened < 0) check_io(-1, p + ": cannot open the file to write a block", errors);
  Handle file(opened, H5Fclose);
  for (const ArrayRef& a : arrays) {
    const std::string what = fmt::format("{}: dataset '{}'", p, a.name);
    Handle dset(check(H5Dopen2(file.get(), a.name.c_str(), H5P_DEFAULT), what + ": cannot open"),
                H5Dclose);
    write_block(dset.get(), dims_of(header.axes), a, block, what, errors);
    check_io(dset.close(), what + ": cannot close dataset", errors);
  }
  check_io(file.close(), p + ": cannot close file", errors);
}

void sync_file(const std::string& file_path) {
  const int fd = ::open(file_path.c_str(), O_RDONLY);
  if (fd < 0) {
    throw std::runtime_error(
        fmt::format("{}: cannot open for fsync: {}", file_path,
                    std::error_code(errno, std::generic_category()).message()));
  }
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0)
    throw std::runtime_error(fmt::format("{}: fsync failed: {}", file_path,
                                         std::error_code(err, std::generic_category()).message()));
}

// Removes `tmp` if it is a file or a symbolic link (a stale temporary of a crashed run), not a
// directory. The driver then creates it afresh: opening it with O_TRUNC, as before, truncated
// whatever file a symbolic or hard link named `tmp` led to.
void remove_temporary(const std::string& tmp) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::symlink_status(tmp, ec);
  if (!ec && (std::filesystem::is_regular_file(st) || std::filesystem::is_symlink(st)))
    std::filesystem::remove(tmp, ec);
}

void rename_into_place(const std::string& tmp, const std::string& path) {
  sync_file(tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("{}: cannot rename '{}' onto it: {}", path, tmp, ec.message()));
}

void write_value_file_impl(const std::string& path, const ValueFileContents& header,
                           const std::vector<ArrayRef>& refs) {
  validate_for_write(path, header, refs, GridBlock::whole(header.axes));
  check_output_file(path, "value file");  // never renamed onto a directory or a device

  Hdf5Session session;
  const std::string tmp = path + ".tmp";
  remove_temporary(tmp);
  try {
    write_hdf5(tmp, header, refs, GridBlock::whole(header.axes), false);
    rename_into_place(tmp, path);
  } catch (...) {
    remove_temporary(tmp);
    throw;
  }
}

// The ranks' blocks must tile the grid: each within it, none overlapping another, their points
// the grid's.
void check_blocks(const std::string& path, const ValueFileContents& header, const GridBlock& block,
                  SlabComm& comm) {
  const int ranks = comm.ranks(), rank = comm.rank();
  const std::size_t n = header.axes.size();
  std::vector<std::int64_t> all(std::size_t(ranks) * 2 * n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    all[(std::size_t(rank) * 2) * n + k] = block.begin[k];
    all[(std::size_t(rank) * 2 + 1) * n + k] = block.end[k];
  }
  comm.sum_all(all);
  check_on_all_ranks(&comm, [&] {
    auto range = [&](int r, std::size_t k) {
      return std::pair{all[(std::size_t(r) * 2) * n + k], all[(std::size_t(r) * 2 + 1) * n + k]};
    };
    auto describe = [&](int r) {
      std::string d;
      for (std::size_t k = 0; k < n; ++k)
        d += fmt::format("{}[{}, {})", k ? " x " : "", range(r, k).first, range(r, k).second);
      return d;
    };
    std::int64_t total = 0;
    for (int r = 0; r < ranks; ++r) {
      std::int64_t points = 1;
      for (std::size_t k = 0; k < n; ++k) {
        const auto [b, e] = range(r, k);
        if (!(0 <= b && b < e && e <= header.axes[k].points))
          throw std::invalid_argument(
              fmt::format("{}: rank {}'s block {} is not within the grid", path, r, describe(r)));
        points *= e - b;
      }
      total += points;
      for (int q = 0; q < r; ++q) {
        bool overlap = true;
        for (std::size_t k = 0; k < n; ++k)
          overlap = overlap && range(q, k).first < range(r, k).second &&
                    range(r, k).first < range(q, k).second;
        if (overlap)
          throw std::invalid_argument(fmt::format("{}: rank {}'s block {} overlaps rank {}'s {}",
                                                  path, r, describe(r), q, describe(q)));
      }
    }
    if (total != point_count(header.axes))
      throw std::invalid_argument(
          fmt::format("{}: the ranks' blocks hold {} of the grid's {} points", path, total,
                      point_count(header.axes)));
  });
}

void write_value_file_blocks(const std::string& path, const ValueFileContents& header,
                             const std::vector<ArrayRef>& refs, const GridBlock& block,
                             SlabComm& comm) {
  const int rank = comm.rank(), ranks = comm.ranks();
  check_on_all_ranks(&comm, [&] {
    validate_for_write(path, header, refs, block);
    if (rank == 0) check_output_file(path, "value file");
  });
  check_blocks(path, header, block, comm);
  const std::string tmp = path + ".tmp";
  try {
    // One rank after the other: the file is one HDF5 file, written by one process at a time.
    for (int turn = 0; turn < ranks; ++turn)
      check_on_all_ranks(&comm, [&] {
        if (rank != turn) return;
        Hdf5Session session;
        if (turn == 0) {
          remove_temporary(tmp);
          write_hdf5(tmp, header, refs, block, true);
        } else {
          write_hdf5_block(tmp, header, refs, block);
        }
        // Each turn on the disk before the next opens the file (a cluster's file system need
        // not show one node's writes to another before they are synced).
        if (turn == ranks - 1)
          rename_into_place(tmp, path);
        else
          sync_file(tmp);
      });
  } catch (...) {
    if (rank == 0) remove_temporary(tmp);
    throw;
  }
}

std::vector<ArrayRef> float_refs(
    const std::vector<std::pair<std::string, std::span<const float>>>& arrays) {
  std::vector<ArrayRef> refs;
  for (const auto& [name, values] : arrays)
    refs.push_back({name, values.data(), values.size(), H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, 4});
  return refs;
}

}  // namespace

const std::vector<std::string>& reserved_value_file_attributes() {
  static const std::vector<std::string> names = {"axis_names", "axis_units",    "lower", "upper",
                                                 "points",     "periodic",      "time",  "rank",
                                                 "format",     "format_version"};
  return names;
}

void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<std::pair<std::string, std::span<const float>>>& arrays) {
  write_value_file_impl(path, header, float_refs(arrays));
}

void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<std::pair<std::string, std::span<const float>>>& arrays,
                      const GridBlock& block, SlabComm* comm) {
  if (!comm || comm->ranks() == 1) return write_value_file(path, header, arrays);
  write_value_file_blocks(path, header, float_refs(arrays), block, *comm);
}

void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<std::pair<std::string, std::span<const double>>>& arrays) {
  std::vector<ArrayRef> refs;
  for (const auto& [name, values] : arrays)
    refs.push_back({name, values.data(), values.size(), H5T_NATIVE_DOUBLE, H5T_IEEE_F32LE, 4});
  write_value_file_impl(path, header, refs);
}

void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<QuantisedDataset>& arrays) {
  std::vector<ArrayRef> refs;
  for (const QuantisedDataset& q : arrays) {
    if (q.bits != 8 && q.bits != 16)
      throw std::invalid_argument(fmt::format(
          "{}: dataset '{}': {} bits; quantised datasets have 8 or 16", path, q.name, q.bits));
    if (!(std::isfinite(q.offset) && std::isfinite(q.step) && q.step > 0 &&
          std::isfinite(q.scale) && q.scale > 0))
      throw std::invalid_argument(fmt::format(
          "{}: dataset '{}': offset {}, step {} and scale {} must be finite, step and scale > 0",
          path, q.name, q.offset, q.step, q.scale));
    const std::uint16_t top = q.bits == 8 ? 255 : 65535;
    if (std::any_of(q.codes.begin(), q.codes.end(), [&](std::uint16_t c) { return c > top; }))
      throw std::invalid_argument(
          fmt::format("{}: dataset '{}': a code exceeds {} bits", path, q.name, q.bits));
    refs.push_back({q.name, q.codes.data(), q.codes.size(), H5T_NATIVE_UINT16,
                    q.bits == 8 ? H5T_STD_U8LE : H5T_STD_U16LE, std::size_t(q.bits / 8), &q});
  }
  write_value_file_impl(path, header, refs);
}

}  // namespace hjzones
