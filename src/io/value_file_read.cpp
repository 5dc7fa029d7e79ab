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
#include <new>
#include <set>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "hdf5_support.hpp"
#include "hjzones/resources.hpp"

namespace hjzones {

namespace {

using namespace h5;

// ---------------------------------------------------------------------------------------------
// Reading

Handle open_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path + ": file not found");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path + ": not an HDF5 file");
  return Handle(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), path + ": cannot open"),
                H5Fclose);
}

struct Attribute {
  Handle attr;
  Handle type;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t count = 0;  // number of elements (1 for a scalar)
};

Attribute open_attribute(hid_t loc, const std::string& name, const std::string& path) {
  const std::string what = fmt::format("{}: attribute '{}'", path, name);
  const htri_t exists = H5Aexists(loc, name.c_str());
  if (exists < 0) fail(what + ": cannot check whether it exists");
  if (exists == 0) throw std::runtime_error(what + " is missing");
  Attribute a;
  a.attr = Handle(check(H5Aopen(loc, name.c_str(), H5P_DEFAULT), what + ": cannot open"), H5Aclose);
  a.type = Handle(check(H5Aget_type(a.attr.get()), what + ": cannot get type"), H5Tclose);
  a.type_class = H5Tget_class(a.type.get());
  Handle space(check(H5Aget_space(a.attr.get()), what + ": cannot get dataspace"), H5Sclose);
  const int ndims = H5Sget_simple_extent_ndims(space.get());
  if (ndims < 0) fail(what + ": cannot get rank");
  if (ndims > 1)
    throw std::runtime_error(
        fmt::format("{} has rank {}, expected a scalar or 1-D array", what, ndims));
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) fail(what + ": cannot get size");
  a.count = static_cast<std::size_t>(n);
  return a;
}

std::vector<std::string> read_strings(Attribute& a, const std::string& name,
                                      const std::string& path) {
  const std::string what = fmt::format("{}: attribute '{}'", path, name);
  if (a.type_class != H5T_STRING) throw std::runtime_error(what + " is not a string attribute");
  std::vector<std::string> out;
  const htri_t variable = H5Tis_variable_str(a.type.get());
  if (variable < 0) fail(what + ": cannot inspect string type");
  if (variable > 0) {
    std::vector<char*> buffer(a.count, nullptr);
    check_status(H5Aread(a.attr.get(), a.type.get(), buffer.data()), what + ": cannot read");
    for (char* s : buffer) out.emplace_back(s != nullptr ? s : "");
    Handle space(check(H5Aget_space(a.attr.get()), what + ": cannot get dataspace"), H5Sclose);
#if H5_VERSION_GE(1, 12, 0)
    H5Treclaim(a.type.get(), space.get(), H5P_DEFAULT, buffer.data());
#else
    H5Dvlen_reclaim(a.type.get(), space.get(), H5P_DEFAULT, buffer.data());
#endif
  } else {
    const std::size_t size = H5Tget_size(a.type.get());
    if (size == 0) fail(what + ": cannot get string size");
    const H5T_str_t pad = H5Tget_strpad(a.type.get());
    std::vector<char> buffer(a.count * size);
    check_status(H5Aread(a.attr.get(), a.type.get(), buffer.data()), what + ": cannot read");
    for (std::size_t i = 0; i < a.count; ++i) {
      std::string s(buffer.data() + i * size, size);
      if (pad == H5T_STR_SPACEPAD) {
        s.erase(s.find_last_not_of(' ') + 1);
      } else {
        s.erase(std::min(s.size(), s.find('\0')));
      }
      out.push_back(std::move(s));
    }
  }
  return out;
}

template <typename T>
std::vector<T> read_numbers(hid_t loc, const std::string& name, hid_t mem_type, bool allow_float,
                            const std::string& path) {
  const std::string what = fmt::format("{}: attribute '{}'", path, name);
  Attribute a = open_attribute(loc, name, path);
  if (a.type_class != H5T_INTEGER && !(allow_float && a.type_class == H5T_FLOAT))
    throw std::runtime_error(fmt::format("{} has the wrong type (expected {})", what,
                                         allow_float ? "a number" : "an integer"));
  std::vector<T> out(a.count);
  check_status(H5Aread(a.attr.get(), mem_type, out.data()), what + ": cannot read");
  return out;
}

template <typename T>
T read_scalar(hid_t loc, const std::string& name, hid_t mem_type, bool allow_float,
              const std::string& path) {
  std::vector<T> v = read_numbers<T>(loc, name, mem_type, allow_float, path);
  if (v.size() != 1)
    throw std::runtime_error(
        fmt::format("{}: attribute '{}' has {} entries, expected 1", path, name, v.size()));
  return v[0];
}

void check_length(std::size_t count, const std::string& name, std::int64_t rank,
                  const std::string& path) {
  if (static_cast<std::int64_t>(count) != rank)
    throw std::runtime_error(fmt::format(
        "{}: attribute '{}' has {} entries, attribute 'rank' is {}", path, name, count, rank));
}

std::string shape_string(const std::vector<hsize_t>& dims) {
  return fmt::format("({})", join(dims, ", "));
}

// Checks a float dataset's shape against the axes.
void check_shape(hid_t dset, const std::string& name, const std::vector<Axis>& axes,
                 const std::string& path) {
  const std::string what = fmt::format("{}: dataset '{}'", path, name);
  Handle space(check(H5Dget_space(dset), what + ": cannot get dataspace"), H5Sclose);
  const int ndims = H5Sget_simple_extent_ndims(space.get());
  if (ndims < 0) fail(what + ": cannot get rank");
  if (static_cast<std::size_t>(ndims) != axes.size())
    throw std::runtime_error(
        fmt::format("{}: attribute 'points' has {} entries, dataset '{}' has rank {}", path,
                    axes.size(), name, ndims));
  std::vector<hsize_t> dims(static_cast<std::size_t>(ndims));
  if (H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
    fail(what + ": cannot get shape");
  std::vector<hsize_t> expected;
  for (const Axis& a : axes) expected.push_back(static_cast<hsize_t>(a.points));
  if (dims != expected)
    throw std::runtime_error(fmt::format("{} has shape {}, attribute 'points' is {}", what,
                                         shape_string(dims), shape_string(expected)));
}

ValueFileContents read_header(hid_t file, const std::string& path) {
  ValueFileContents h;
  {
    Attribute a = open_attribute(file, "format", path);
    const std::vector<std::string> format = read_strings(a, "format", path);
    if (format.size() != 1 || format[0] != kFormat)
      throw std::runtime_error(fmt::format("{}: attribute 'format' is '{}', expected '{}'", path,
                                           join(format, ","), kFormat));
  }
  const auto version =
      read_scalar<std::int64_t>(file, "format_version", H5T_NATIVE_INT64, false, path);
  if (version != kFormatVersion)
    throw std::runtime_error(fmt::format("{}: format_version {} is not supported (expected {})",
                                         path, version, kFormatVersion));
  const auto rank = read_scalar<std::int64_t>(file, "rank", H5T_NATIVE_INT64, false, path);
  if (rank < 1 || rank > 7)
    throw std::runtime_error(fmt::format("{}: attribute 'rank' is {}, expected 1..7", path, rank));

  auto read_string_array = [&](const char* name) {
    Attribute a = open_attribute(file, name, path);
    std::vector<std::string> v = read_strings(a, name, path);
    check_length(v.size(), name, rank, path);
    return v;
  };
  auto read_array = [&]<typename T>(const char* name, hid_t mem_type, bool allow_float, T) {
    std::vector<T> v = read_numbers<T>(file, name, mem_type, allow_float, path);
    check_length(v.size(), name, rank, path);
    return v;
  };
  const std::vector<std::string> names = read_string_array("axis_names");
  const std::vector<std::string> units = read_string_array("axis_units");
  const std::vector<double> lower = read_array("lower", H5T_NATIVE_DOUBLE, true, 0.0);
  const std::vector<double> upper = read_array("upper", H5T_NATIVE_DOUBLE, true, 0.0);
  const std::vector<std::int64_t> points =
      read_array("points", H5T_NATIVE_INT64, false, std::int64_t{0});
  const std::vector<std::int64_t> periodic =
      read_array("periodic", H5T_NATIVE_INT64, false, std::int64_t{0});
  h.time = read_scalar<double>(file, "time", H5T_NATIVE_DOUBLE, true, path);

  // validate_axes' rules, checked here to name the attribute and the axis.
  for (std::int64_t k = 0; k < rank; ++k) {
    if (names[k].empty())
      throw std::runtime_error(fmt::format(
          "{}: attribute 'axis_names' entry {} is empty; axis names must not be empty", path, k));
    for (std::int64_t j = 0; j < k; ++j)
      if (names[j] == names[k])
        throw std::runtime_error(
            fmt::format("{}: attribute 'axis_names' has '{}' twice (entries {} and {}); axis names "
                        "must be unique",
                        path, names[k], j, k));
    for (const auto& [attribute, value] : {std::pair{"lower", lower[k]}, {"upper", upper[k]}})
      if (!std::isfinite(value))
        throw std::runtime_error(
            fmt::format("{}: attribute '{}' of axis '{}' is {}; it must be finite", path, attribute,
                        names[k], value));
    if (!(upper[k] > lower[k]))
      throw std::runtime_error(
          fmt::format("{}: attribute 'upper' of axis '{}' ({}) must be greater than attribute "
                      "'lower' ({})",
                      path, names[k], upper[k], lower[k]));
  }
  std::int64_t total = 1;
  for (std::int64_t k = 0; k < rank; ++k) {
    // Axis::validate's minimum; `points` is an int in memory.
    constexpr std::int64_t kMinPoints = 3, kMaxPoints = std::numeric_limits<int>::max();
    if (points[k] < kMinPoints || points[k] > kMaxPoints)
      throw std::runtime_error(
          fmt::format("{}: attribute 'points' of axis '{}' is {}; it must be in [{}, {}]", path,
                      names[k], points[k], kMinPoints, kMaxPoints));
    if (total > std::numeric_limits<std::int64_t>::max() / points[k])
      throw std::runtime_error(
          fmt::format("{}: attribute 'points' ({}): the number of grid points overflows a 64-bit "
                      "integer",
                      path, join(points, ", ")));
    total *= points[k];
    if (periodic[k] != 0 && periodic[k] != 1)
      throw std::runtime_error(fmt::format(
          "{}: attribute 'periodic' entry {} is {}, expected 0 or 1", path, k, periodic[k]));
    h.axes.push_back(Axis{names[k], units[k], lower[k], upper[k], static_cast<int>(points[k]),
                          periodic[k] == 1});
  }
  try {  // in case it gains rules not checked above
    validate_axes(h.axes, path);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  if (!std::isfinite(h.time))
    throw std::runtime_error(fmt::format("{}: attribute 'time' ({}) is not finite", path, h.time));

  // Free-form metadata: every other scalar string attribute.
  std::vector<std::string> attr_names;
  hsize_t idx = 0;
  check_status(H5Aiterate2(
                   file, H5_INDEX_NAME, H5_ITER_INC, &idx,
                   [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
                     static_cast<std::vector<std::string>*>(data)->emplace_back(name);
                     return 0;
                   },
                   &attr_names),
               path + ": cannot list attributes");
  for (const std::string& name : attr_names) {
    if (reserved_set().count(name) != 0) continue;
    Attribute a = open_attribute(file, name, path);
    if (a.type_class != H5T_STRING || a.count != 1) {
      h.non_string_attributes.push_back(name);
      continue;
    }
    h.attributes[name] = read_strings(a, name, path)[0];
  }

  // Float datasets in the root group, in name order.
  H5G_info_t info;
  check_status(H5Gget_info(file, &info), path + ": cannot get root group info");
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len =
        H5Lget_name_by_idx(file, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) fail(path + ": cannot list the root group");
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    if (H5Lget_name_by_idx(file, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                           H5P_DEFAULT) < 0)
      fail(path + ": cannot list the root group");
    name.resize(static_cast<std::size_t>(len));
    Handle obj(H5Oopen(file, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj.valid()) {  // e.g. a dangling link: not a dataset of ours
      H5Eclear2(H5E_DEFAULT);
      continue;
    }
    if (H5Iget_type(obj.get()) != H5I_DATASET) continue;
    Handle type(check(H5Dget_type(obj.get()), path + ": dataset '" + name + "': cannot get type"),
                H5Tclose);
    const H5T_class_t type_class = H5Tget_class(type.get());
    const bool quantised = type_class == H5T_INTEGER &&
                           H5Aexists(obj.get(), quantisation_offset_attribute) > 0 &&
                           H5Aexists(obj.get(), quantisation_step_attribute) > 0 &&
                           H5Aexists(obj.get(), quantisation_scale_attribute) > 0;
    if (type_class != H5T_FLOAT && !quantised) continue;
    check_shape(obj.get(), name, h.axes, path);
    if (quantised) {
      const std::size_t bytes = H5Tget_size(type.get());
      if (H5Tget_sign(type.get()) != H5T_SGN_NONE || (bytes != 1 && bytes != 2))
        throw std::runtime_error(fmt::format(
            "{}: dataset '{}': a quantised dataset holds unsigned 8- or 16-bit codes", path, name));
      h.quantised_bits[name] = int(8 * bytes);
    }
    h.datasets.push_back(name);
  }
  if (h.datasets.empty())
    throw std::runtime_error(path + ": no float dataset in the root group (expected e.g. 'value')");
  return h;
}

}  // namespace

ValueFileContents read_value_file_header(const std::string& path) {
  Hdf5Session session;
  Handle file = open_file(path);
  return read_header(file.get(), path);
}

std::vector<float> read_value_dataset(const std::string& path, const std::string& dataset) {
  Hdf5Session session;
  Handle file = open_file(path);
  const ValueFileContents h = read_header(file.get(), path);
  if (std::find(h.datasets.begin(), h.datasets.end(), dataset) == h.datasets.end())
    throw std::runtime_error(fmt::format("{}: dataset '{}' not found (float datasets present: {})",
                                         path, dataset, join(h.datasets, ", ")));
  const std::string what = fmt::format("{}: dataset '{}'", path, dataset);
  Handle dset(check(H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT), what + ": cannot open"),
              H5Dclose);
  check_shape(dset.get(), dataset, h.axes, path);
  // A small file can declare a huge dataset (chunks never written): refuse it before allocating.
  const std::int64_t count = point_count(h.axes);
  const double gib = static_cast<double>(count) * sizeof(float) / (1u << 30);
  const std::int64_t memory = physical_memory_bytes();
  if (memory > 0 && static_cast<double>(count) * sizeof(float) > static_cast<double>(memory))
    throw std::runtime_error(fmt::format(
        "{} has {} values ({:.1f} GiB as float32), more than this machine's physical memory "
        "({:.1f} GiB)",
        what, count, gib, static_cast<double>(memory) / (1u << 30)));
  std::vector<float> values;
  try {
    values.resize(static_cast<std::size_t>(count));
  } catch (const std::bad_alloc&) {
    throw std::runtime_error(fmt::format(
        "{}: cannot allocate {:.1f} GiB for its {} values: out of memory", what, gib, count));
  }
  if (!h.quantised_bits.count(dataset)) {
    check_status(
        H5Dread(dset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
        what + ": cannot read");
    return values;
  }
  auto attribute = [&](const char* name) {
    return read_scalar<double>(dset.get(), name, H5T_NATIVE_DOUBLE, true, what);
  };
  const double offset = attribute(quantisation_offset_attribute);
  const double step = attribute(quantisation_step_attribute);
  const double scale = attribute(quantisation_scale_attribute);
  if (!(std::isfinite(offset) && std::isfinite(step) && step > 0 && std::isfinite(scale) &&
        scale > 0))
    throw std::runtime_error(
        fmt::format("{}: quantisation offset {}, step {} and scale {} must be "
                    "finite, step and scale > 0",
                    what, offset, step, scale));
  std::vector<std::uint16_t> codes(values.size());
  check_status(H5Dread(dset.get(), H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, codes.data()),
               what + ": cannot read");
  for (std::size_t i = 0; i < codes.size(); ++i)
    values[i] = decode_quantised(offset, step, scale, codes[i]);
  return values;
}

}  // namespace hjzones
