// Writes the seed corpus of fuzz_value_file: tiny value files of rank 1 to 3 written with
// write_value_file (with and without a "baseline" dataset), and a few variants edited with the
// HDF5 API afterwards so that the seeds reach the reader's other branches (fixed-length strings,
// integer bounds, float64 data, objects that are not float datasets, a dataset of the wrong shape).
//
//   value_file_seeds DIR    (scripts: build-fuzz/fuzz/value_file_seeds fuzz/corpus/fuzz_value_file)
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hjzones/value_file.hpp"

namespace {

using hjzones::Axis;
using hjzones::ValueFileContents;

constexpr double pi = std::numbers::pi;

void check(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("value_file_seeds: " + what);
}

ValueFileContents header(int rank) {
  const std::vector<Axis> all = {Axis{"x", "m", -1.0, 1.0, 4, false},
                                 Axis{"y", "m", 0.0, 3.0, 3, false},
                                 Axis{"theta", "rad", -pi, pi, 5, true}};
  ValueFileContents h;
  h.axes.assign(all.begin(), all.begin() + rank);
  h.time = 0.5 * rank;
  return h;
}

std::vector<float> values(const ValueFileContents& h, float offset) {
  std::vector<float> v(static_cast<std::size_t>(hjzones::point_count(h.axes)));
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = offset + 0.25f * static_cast<float>(i) - 1.0f;
  return v;
}

void write(const std::string& path, const ValueFileContents& h, bool baseline) {
  const std::vector<float> value = values(h, 0.0f), base = values(h, 0.5f);
  std::vector<std::pair<std::string, std::span<const float>>> arrays = {{"value", value}};
  if (baseline) arrays.emplace_back("baseline", base);
  hjzones::write_value_file(path, h, arrays);
}

// Opens `path` read-write, runs `edit(file)`, closes it.
template <class Edit>
void edit_file(const std::string& path, Edit edit) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  check(file >= 0, path + ": cannot open");
  edit(file);
  check(H5Fclose(file) >= 0, path + ": cannot close");
}

void write_fixed_strings(hid_t loc, const char* name, const std::vector<std::string>& items,
                         H5T_str_t pad, bool scalar) {
  std::size_t size = 1;
  for (const std::string& s : items) size = std::max(size, s.size() + 1);
  std::string buffer(items.size() * size, pad == H5T_STR_SPACEPAD ? ' ' : '\0');
  for (std::size_t i = 0; i < items.size(); ++i)
    buffer.replace(i * size, items[i].size(), items[i]);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, size);
  H5Tset_strpad(type, pad);
  const hsize_t dims[1] = {items.size()};
  const hid_t space = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, dims, nullptr);
  if (H5Aexists(loc, name) > 0) H5Adelete(loc, name);
  const hid_t attr = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  check(attr >= 0 && H5Awrite(attr, type, buffer.data()) >= 0, std::string("attribute ") + name);
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

void write_dataset(hid_t loc, const char* name, hid_t file_type, hid_t mem_type,
                   const std::vector<hsize_t>& dims, const void* data) {
  const hid_t space = H5Screate_simple(int(dims.size()), dims.data(), nullptr);
  const hid_t dset = H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(dset >= 0 && H5Dwrite(dset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0,
        std::string("dataset ") + name);
  H5Dclose(dset);
  H5Sclose(space);
}

void run(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  auto at = [&](const char* name) { return (dir / name).string(); };

  for (int rank = 1; rank <= 3; ++rank) {
    write(at(("rank" + std::to_string(rank) + ".h5").c_str()), header(rank), false);
    write(at(("rank" + std::to_string(rank) + "_baseline.h5").c_str()), header(rank), true);
  }

  // Free-form string metadata, as `hjzones compute` stores it.
  ValueFileContents meta = header(2);
  meta.attributes = {{"scheme", "eno2"},
                     {"rk", "2"},
                     {"cfl", "0.75"},
                     {"scenario", "[scenario]\nmaneuver = \"turn\"\n"}};
  write(at("rank2_metadata.h5"), meta, true);

  // Fixed-length (NUL- and space-padded) strings instead of variable-length ones.
  write(at("rank2_fixed_strings.h5"), header(2), false);
  edit_file(at("rank2_fixed_strings.h5"), [](hid_t f) {
    write_fixed_strings(f, "format", {"hjzones-value"}, H5T_STR_NULLTERM, true);
    write_fixed_strings(f, "axis_names", {"x", "y"}, H5T_STR_NULLPAD, false);
    write_fixed_strings(f, "axis_units", {"m", "m"}, H5T_STR_SPACEPAD, false);
    write_fixed_strings(f, "scheme", {"weno5"}, H5T_STR_SPACEPAD, true);
  });

  // Integer bounds, and a baseline stored as float64.
  write(at("rank3_int_bounds_f64.h5"), header(3), false);
  edit_file(at("rank3_int_bounds_f64.h5"), [](hid_t f) {
    H5Adelete(f, "upper");
    const std::vector<std::int64_t> upper = {1, 3, 4};
    const hsize_t dims[1] = {3};
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    const hid_t attr = H5Acreate2(f, "upper", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    check(attr >= 0 && H5Awrite(attr, H5T_NATIVE_INT64, upper.data()) >= 0, "upper");
    H5Aclose(attr);
    H5Sclose(space);
    std::vector<double> base(4 * 3 * 5, 0.5);
    write_dataset(f, "baseline", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {4, 3, 5}, base.data());
  });

  // Objects the reader must skip: an integer dataset, a group, a dangling soft link and a
  // non-string attribute.
  write(at("rank2_other_objects.h5"), header(2), false);
  edit_file(at("rank2_other_objects.h5"), [](hid_t f) {
    std::vector<std::int32_t> mask(4 * 3, 1);
    write_dataset(f, "mask", H5T_STD_I32LE, H5T_NATIVE_INT32, {4, 3}, mask.data());
    const hid_t group = H5Gcreate2(f, "meta", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    check(group >= 0, "group");
    H5Gclose(group);
    check(H5Lcreate_soft("/nowhere", f, "dangling", H5P_DEFAULT, H5P_DEFAULT) >= 0, "soft link");
    const std::int64_t one = 1;
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(f, "count", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    check(attr >= 0 && H5Awrite(attr, H5T_NATIVE_INT64, &one) >= 0, "count");
    H5Aclose(attr);
    H5Sclose(space);
  });

  // A float dataset whose shape does not match the axes: the header is refused.
  write(at("rank1_wrong_shape.h5"), header(1), false);
  edit_file(at("rank1_wrong_shape.h5"), [](hid_t f) {
    const std::vector<float> v(5, 1.0f);
    write_dataset(f, "extra", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {5}, v.data());
  });

  // Not an HDF5 file.
  std::ofstream(at("not_hdf5.txt")) << "hjzones-value\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  try {
    run(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
