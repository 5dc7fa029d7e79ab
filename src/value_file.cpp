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

namespace hjzones {

namespace {

constexpr const char* kFormat = "hjzones-value";
constexpr std::int64_t kFormatVersion = 1;
constexpr hsize_t kChunkBytes = hsize_t{1} << 20;

// Owns one hid_t and closes it with the matching H5*close function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      close();
      id_ = other.id_;
      closer_ = other.closer_;
      other.id_ = -1;
    }
    return *this;
  }
  ~Handle() { close(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now; returns the close function's status (>= 0 on success).
  herr_t close() {
    herr_t status = 0;
    if (id_ >= 0 && closer_ != nullptr) status = closer_(id_);
    id_ = -1;
    return status;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

// Serialises this module's HDF5 calls and silences HDF5's automatic error printing for the
// lifetime of the object (the previous handler is restored afterwards). Create it before any
// Handle.
class Hdf5Session {
 public:
  Hdf5Session() : lock_(mutex()) {
    H5Eget_auto2(H5E_DEFAULT, &old_func_, &old_data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  Hdf5Session(const Hdf5Session&) = delete;
  Hdf5Session& operator=(const Hdf5Session&) = delete;
  ~Hdf5Session() {
    H5Eclear2(H5E_DEFAULT);
    H5Eset_auto2(H5E_DEFAULT, old_func_, old_data_);
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  H5E_auto2_t old_func_ = nullptr;
  void* old_data_ = nullptr;
};

// The most specific message on HDF5's error stack (empty if none); clears the stack.
std::string hdf5_detail() {
  std::string detail;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* err, void* data) -> herr_t {
        auto* out = static_cast<std::string*>(data);
        if (out->empty() && err->desc != nullptr) *out = err->desc;
        return 0;
      },
      &detail);
  H5Eclear2(H5E_DEFAULT);
  return detail;
}

[[noreturn]] void fail(const std::string& message) {
  const std::string detail = hdf5_detail();
  throw std::runtime_error(detail.empty() ? message : message + " (HDF5: " + detail + ")");
}

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return id;
}

void check_status(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

// (fmt::join trips GCC 12's -Wstringop-overflow in sanitizer builds.)
template <typename T>
std::string join(const std::vector<T>& items, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += fmt::format("{}", items[i]);
  }
  return out;
}

const std::set<std::string>& reserved_set() {
  static const std::set<std::string> s(reserved_value_file_attributes().begin(),
                                       reserved_value_file_attributes().end());
  return s;
}

// ---------------------------------------------------------------------------------------------
// Writing

struct ArrayRef {
  const std::string& name;
  const void* data;
  std::size_t size;
};

void validate_for_write(const std::string& path, const ValueFileContents& header,
                        const std::vector<ArrayRef>& arrays) {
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
  const std::int64_t expected = point_count(header.axes);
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
          fmt::format("{}: dataset '{}' has {} values, expected {} (= point count of the axes)",
                      path, a.name, a.size, expected));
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
// axis that does not fit is cut, and the slower ones get chunk length 1.
std::vector<hsize_t> chunk_dims(const std::vector<hsize_t>& dims, hsize_t element_bytes) {
  const hsize_t budget = std::max<hsize_t>(1, kChunkBytes / element_bytes);
  std::vector<hsize_t> chunk(dims.size(), 1);
  hsize_t product = 1;
  for (std::size_t k = dims.size(); k-- > 0;) {
    chunk[k] = std::min(dims[k], std::max<hsize_t>(1, budget / product));
    product *= chunk[k];
    if (chunk[k] < dims[k]) break;
  }
  return chunk;
}

void write_dataset(hid_t file, const std::vector<hsize_t>& dims, const ArrayRef& array,
                   hid_t mem_type, const std::string& path) {
  const std::string what = fmt::format("{}: dataset '{}'", path, array.name);
  Handle space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                     what + ": cannot create dataspace"),
               H5Sclose);
  Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), what + ": H5Pcreate failed"), H5Pclose);
  const std::vector<hsize_t> chunk = chunk_dims(dims, sizeof(float));
  check_status(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
               what + ": cannot set chunking");
  if (deflate_available())
    check_status(H5Pset_deflate(dcpl.get(), 1), what + ": cannot set deflate");
  check_status(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), what + ": H5Pset_fill_time");
  Handle dset(check(H5Dcreate2(file, array.name.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT,
                               dcpl.get(), H5P_DEFAULT),
                    what + ": cannot create dataset"),
              H5Dclose);
  check_status(H5Dwrite(dset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, array.data),
               what + ": cannot write data");
  check_status(dset.close(), what + ": cannot close dataset");
}

// Writes the complete file at `file_path` and closes it.
void write_hdf5(const std::string& file_path, const ValueFileContents& header,
                const std::vector<ArrayRef>& arrays, hid_t mem_type) {
  const std::string& p = file_path;
  Handle file(check(H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                    p + ": cannot create file"),
              H5Fclose);
  const hid_t f = file.get();
  const std::size_t rank = header.axes.size();
  std::vector<std::string> names, units;
  std::vector<double> lower, upper;
  std::vector<std::int64_t> points;
  std::vector<std::uint8_t> periodic;
  std::vector<hsize_t> dims;
  for (const Axis& a : header.axes) {
    names.push_back(a.name);
    units.push_back(a.unit);
    lower.push_back(a.lower);
    upper.push_back(a.upper);
    points.push_back(a.points);
    periodic.push_back(a.periodic ? 1 : 0);
    dims.push_back(static_cast<hsize_t>(a.points));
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
  for (const ArrayRef& a : arrays) write_dataset(f, dims, a, mem_type, p);
  check_status(file.close(), p + ": cannot close file");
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

template <typename T>
void write_value_file_impl(const std::string& path, const ValueFileContents& header,
                           const std::vector<std::pair<std::string, std::span<const T>>>& arrays,
                           hid_t mem_type) {
  std::vector<ArrayRef> refs;
  for (const auto& [name, values] : arrays) refs.push_back({name, values.data(), values.size()});
  validate_for_write(path, header, refs);

  Hdf5Session session;
  const std::string tmp = path + ".tmp";
  try {
    write_hdf5(tmp, header, refs, mem_type);
    sync_file(tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec)
      throw std::runtime_error(
          fmt::format("{}: cannot rename '{}' onto it: {}", path, tmp, ec.message()));
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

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

  std::int64_t total = 1;
  for (std::int64_t k = 0; k < rank; ++k) {
    if (points[k] < 1 || points[k] > std::numeric_limits<int>::max() ||
        total > std::numeric_limits<std::int64_t>::max() / points[k])
      throw std::runtime_error(
          fmt::format("{}: attribute 'points' entry {} ({}) is out of range", path, k, points[k]));
    total *= points[k];
    if (periodic[k] != 0 && periodic[k] != 1)
      throw std::runtime_error(fmt::format(
          "{}: attribute 'periodic' entry {} is {}, expected 0 or 1", path, k, periodic[k]));
    h.axes.push_back(Axis{names[k], units[k], lower[k], upper[k], static_cast<int>(points[k]),
                          periodic[k] == 1});
  }
  try {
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
    if (a.type_class != H5T_STRING || a.count != 1) continue;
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
    if (H5Tget_class(type.get()) != H5T_FLOAT) continue;
    check_shape(obj.get(), name, h.axes, path);
    h.datasets.push_back(name);
  }
  if (h.datasets.empty())
    throw std::runtime_error(path + ": no float dataset in the root group (expected e.g. 'value')");
  return h;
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
  write_value_file_impl(path, header, arrays, H5T_NATIVE_FLOAT);
}

void write_value_file(const std::string& path, const ValueFileContents& header,
                      const std::vector<std::pair<std::string, std::span<const double>>>& arrays) {
  write_value_file_impl(path, header, arrays, H5T_NATIVE_DOUBLE);
}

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
  std::vector<float> values(static_cast<std::size_t>(point_count(h.axes)));
  check_status(H5Dread(dset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
               what + ": cannot read");
  return values;
}

}  // namespace hjzones
