#include "hjzones/value_file.hpp"

#include <hdf5.h>
#include <omp.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace fs = std::filesystem;
using hjzones::Axis;
using hjzones::ValueFileContents;

namespace {

// A fresh directory per test, removed afterwards.
class ValueFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("hjzones_value_file_{}_{}_{}", ::getpid(), counter++, info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    // Every HDF5 file and object opened by the module (also on error paths) has been closed.
    EXPECT_EQ(H5Fget_obj_count(static_cast<hid_t>(H5F_OBJ_ALL), H5F_OBJ_ALL), 0);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// x: 11 nodes on [-1, 1]; y: 7 nodes on [0, 3]; theta: 8 nodes on [-pi, pi), periodic.
ValueFileContents header_3d() {
  ValueFileContents h;
  h.axes = {Axis{"x", "m", -1.0, 1.0, 11, false}, Axis{"y", "m", 0.0, 3.0, 7, false},
            Axis{"theta", "rad", -std::numbers::pi, std::numbers::pi, 8, true}};
  h.time = 1.25;
  h.attributes = {{"scheme", "weno5"},
                  {"rk", "3"},
                  {"cfl", "0.8"},
                  {"scenario", "name = \"dubins\"\n# speed in m/s, angle θ\nspeed = 1.0\n"}};
  return h;
}

// Independent truth for the element at (i, j, k) of the 11 x 7 x 8 grid.
float value_at(int i, int j, int k) {
  return 100.0f * i + 10.0f * j + k + 0.25f;
}

std::vector<float> values_3d() {
  std::vector<float> v;
  for (int i = 0; i < 11; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 8; ++k) v.push_back(value_at(i, j, k));
  return v;
}

using FloatArrays = std::vector<std::pair<std::string, std::span<const float>>>;
using DoubleArrays = std::vector<std::pair<std::string, std::span<const double>>>;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs a shell command and returns its standard output.
std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  ::pclose(pipe);
  return out;
}

bool have_h5py() {
  return fs::exists("/usr/bin/python3") &&
         std::system("/usr/bin/python3 -c 'import h5py, numpy' >/dev/null 2>&1") == 0;
}

// `count` floats with random bit patterns (NaNs included): incompressible, so the deflate filter
// gives up on them and the chunks are stored as they are.
std::vector<float> random_bits(std::size_t count) {
  std::vector<float> v(count);
  std::uint64_t state = 0x9E3779B97F4A7C15u;
  for (float& x : v) {
    state = state * 6364136223846793005u + 1442695040888963407u;
    x = std::bit_cast<float>(static_cast<std::uint32_t>(state >> 32));
  }
  return v;
}

// Runs `child` in a forked process, which ends with std::exit(child()) so that the exit handlers
// (HDF5's included) run; returns the wait status. The child must not use gtest assertions.
int run_in_child(const std::function<int()>& child) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 99;
    try {
      code = child();
    } catch (...) {
      code = 98;
    }
    std::exit(code);
  }
  int status = 0;
  if (pid < 0 || ::waitpid(pid, &status, 0) != pid) return -1;
  return status;
}

std::string describe_wait_status(int status) {
  if (status == -1) return "fork or waitpid failed";
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  if (WIFEXITED(status)) return fmt::format("exited with code {}", WEXITSTATUS(status));
  return fmt::format("wait status {}", status);
}

// Replaces (or adds) an attribute of `/` in an existing file with the plain HDF5 API: `count`
// elements of `type` (a 1-D attribute; scalar if `scalar`).
void replace_attribute(const std::string& path, const std::string& name, hid_t type,
                       const void* data, hsize_t count, bool scalar = false) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << path;
  if (H5Aexists(f, name.c_str()) > 0) {
    ASSERT_GE(H5Adelete(f, name.c_str()), 0);
  }
  const hid_t space = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr);
  const hid_t a = H5Acreate2(f, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(a, 0) << name;
  EXPECT_GE(H5Awrite(a, type, data), 0) << name;
  H5Aclose(a);
  H5Sclose(space);
  H5Fclose(f);
}

void replace_int64s(const std::string& path, const std::string& name,
                    const std::vector<std::int64_t>& v) {
  replace_attribute(path, name, H5T_NATIVE_INT64, v.data(), v.size());
}

void replace_doubles(const std::string& path, const std::string& name,
                     const std::vector<double>& v) {
  replace_attribute(path, name, H5T_NATIVE_DOUBLE, v.data(), v.size());
}

// Variable-length UTF-8 strings, as the writer stores them.
void replace_strings(const std::string& path, const std::string& name,
                     const std::vector<std::string>& v, bool scalar = false) {
  std::vector<const char*> pointers;
  for (const std::string& x : v) pointers.push_back(x.c_str());
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  replace_attribute(path, name, type, pointers.data(), v.size(), scalar);
  H5Tclose(type);
}

// Replaces dataset `name` by a chunked float32 dataset of shape `dims` that is never written (so
// the file stays small however large the shape).
void replace_with_unwritten_dataset(const std::string& path, const std::string& name,
                                    const std::vector<hsize_t>& dims) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << path;
  if (H5Lexists(f, name.c_str(), H5P_DEFAULT) > 0) {
    ASSERT_GE(H5Ldelete(f, name.c_str(), H5P_DEFAULT), 0);
  }
  const int rank = static_cast<int>(dims.size());
  const hid_t space = H5Screate_simple(rank, dims.data(), nullptr);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  std::vector<hsize_t> chunk(dims.size(), 1);
  chunk.back() = std::min<hsize_t>(dims.back(), 1024);
  ASSERT_GE(H5Pset_chunk(dcpl, rank, chunk.data()), 0);
  const hid_t d =
      H5Dcreate2(f, name.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  H5Dclose(d);
  H5Pclose(dcpl);
  H5Sclose(space);
  H5Fclose(f);
}

// A value file on `axes` (values all zero) at `path`.
void write_zeros(const std::string& path, const std::vector<Axis>& axes) {
  ValueFileContents h;
  h.axes = axes;
  const std::vector<float> v(static_cast<std::size_t>(hjzones::point_count(axes)), 0.0f);
  hjzones::write_value_file(path, h, FloatArrays{{"value", v}});
}

void expect_contains(const std::string& msg, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << msg;
}

void expect_same_axes(const std::vector<Axis>& got, const std::vector<Axis>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(got[k].name, want[k].name) << k;
    EXPECT_EQ(got[k].unit, want[k].unit) << k;
    EXPECT_EQ(got[k].lower, want[k].lower) << k;
    EXPECT_EQ(got[k].upper, want[k].upper) << k;
    EXPECT_EQ(got[k].points, want[k].points) << k;
    EXPECT_EQ(got[k].periodic, want[k].periodic) << k;
  }
}

TEST_F(ValueFileTest, RoundTrip3DPeriodicFloatAndDouble) {
  const ValueFileContents h = header_3d();
  const std::vector<float> value = values_3d();
  std::vector<double> baseline;  // not representable in float32: must round to nearest
  for (float v : value) baseline.push_back(v / 3.0);

  const std::string pf = file("float.h5");
  hjzones::write_value_file(pf, h, FloatArrays{{"value", value}});
  const std::string pd = file("double.h5");
  hjzones::write_value_file(pd, h, DoubleArrays{{"value", baseline}, {"baseline", baseline}});
  EXPECT_FALSE(fs::exists(pf + ".tmp"));
  EXPECT_FALSE(fs::exists(pd + ".tmp"));

  const ValueFileContents rf = hjzones::read_value_file_header(pf);
  expect_same_axes(rf.axes, h.axes);
  EXPECT_EQ(rf.time, 1.25);
  EXPECT_EQ(rf.attributes, h.attributes);
  EXPECT_EQ(rf.datasets, (std::vector<std::string>{"value"}));
  EXPECT_EQ(hjzones::read_value_dataset(pf, "value"), value);

  const ValueFileContents rd = hjzones::read_value_file_header(pd);
  expect_same_axes(rd.axes, h.axes);
  EXPECT_EQ(rd.datasets, (std::vector<std::string>{"baseline", "value"}));
  std::vector<float> rounded;
  for (double d : baseline) rounded.push_back(static_cast<float>(d));
  EXPECT_EQ(hjzones::read_value_dataset(pd, "baseline"), rounded);
  EXPECT_EQ(hjzones::read_value_dataset(pd, "value"), rounded);
}

TEST_F(ValueFileTest, InfinitiesAndNanSurvive) {
  ValueFileContents h;
  h.axes = {Axis{"x", "", 0.0, 1.0, 5, false}};
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> d = {inf, -inf, std::nan(""), 1e300, -1e300};
  const std::vector<float> f = {static_cast<float>(inf), static_cast<float>(-inf), std::nanf(""),
                                3.0e38f, -1.5f};
  const std::string path = file("inf.h5");
  hjzones::write_value_file(path, h, DoubleArrays{{"value", d}});
  std::vector<float> r = hjzones::read_value_dataset(path, "value");
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[0], std::numeric_limits<float>::infinity());
  EXPECT_EQ(r[1], -std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(r[2]));
  EXPECT_EQ(r[3], std::numeric_limits<float>::infinity());  // overflow rounds to infinity
  EXPECT_EQ(r[4], -std::numeric_limits<float>::infinity());

  hjzones::write_value_file(path, h, FloatArrays{{"value", f}});
  r = hjzones::read_value_dataset(path, "value");
  EXPECT_EQ(r[0], f[0]);
  EXPECT_EQ(r[1], f[1]);
  EXPECT_TRUE(std::isnan(r[2]));
  EXPECT_EQ(r[3], f[3]);
  EXPECT_EQ(r[4], f[4]);
}

TEST_F(ValueFileTest, Rank1And7RoundTrip) {
  for (int rank : {1, 7}) {
    ValueFileContents h;
    for (int k = 0; k < rank; ++k)
      h.axes.push_back(Axis{fmt::format("a{}", k), "u", -k - 1.0, k + 1.0, 3 + k % 2, k % 2 == 1});
    std::vector<float> v(static_cast<std::size_t>(hjzones::point_count(h.axes)));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(i) - 7.5f;
    const std::string path = file(fmt::format("rank{}.h5", rank));
    hjzones::write_value_file(path, h, FloatArrays{{"value", v}});
    const ValueFileContents r = hjzones::read_value_file_header(path);
    expect_same_axes(r.axes, h.axes);
    EXPECT_TRUE(r.attributes.empty());
    EXPECT_EQ(hjzones::read_value_dataset(path, "value"), v);
  }
}

// A 3 x 300 x 1000 grid (3.6 MB of float32) must be chunked into pieces of at most 1 MiB,
// compressed if deflate is available, and checksummed.
TEST_F(ValueFileTest, LargeArrayIsChunkedAndCompressed) {
  ValueFileContents h;
  h.axes = {Axis{"a", "", 0, 1, 3, false}, Axis{"b", "", 0, 1, 300, false},
            Axis{"c", "", 0, 1, 1000, true}};
  std::vector<float> v(900000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sin(0.001f * static_cast<float>(i));
  const std::string path = file("large.h5");
  hjzones::write_value_file(path, h, FloatArrays{{"value", v}});
  EXPECT_EQ(hjzones::read_value_dataset(path, "value"), v);

  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  hid_t d = H5Dopen2(f, "value", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  hid_t dcpl = H5Dget_create_plist(d);
  ASSERT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED);
  hsize_t chunk[3] = {0, 0, 0};
  ASSERT_EQ(H5Pget_chunk(dcpl, 3, chunk), 3);
  EXPECT_LE(chunk[0] * chunk[1] * chunk[2] * 4, hsize_t{1} << 20);
  EXPECT_EQ(chunk[2], 1000u);  // the contiguous axis stays whole
  unsigned flags = 0;
  std::size_t nelem = 0;
  if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    ASSERT_EQ(H5Pget_nfilters(dcpl), 3);  // shuffle, deflate, then the Fletcher32 checksum
    EXPECT_EQ(H5Pget_filter2(dcpl, 0, &flags, &nelem, nullptr, 0, nullptr, nullptr),
              H5Z_FILTER_SHUFFLE);
    nelem = 1;
    unsigned level = 0;
    EXPECT_EQ(H5Pget_filter2(dcpl, 1, &flags, &nelem, &level, 0, nullptr, nullptr),
              H5Z_FILTER_DEFLATE);
    EXPECT_EQ(level, 1u);
  } else {
    ASSERT_EQ(H5Pget_nfilters(dcpl), 1);
  }
  nelem = 0;
  EXPECT_EQ(
      H5Pget_filter2(dcpl, H5Pget_nfilters(dcpl) - 1, &flags, &nelem, nullptr, 0, nullptr, nullptr),
      H5Z_FILTER_FLETCHER32);
  EXPECT_EQ(flags & H5Z_FLAG_OPTIONAL, 0u);  // mandatory: a chunk is never stored without it
  H5Pclose(dcpl);
  H5Dclose(d);
  H5Fclose(f);
}

// Every stored chunk of `dataset` in `path`: its offset and its filtered bytes, as HDF5 reads
// them raw (H5Dread_chunk, no filter undone).
std::map<std::vector<hsize_t>, std::vector<unsigned char>> raw_chunks(const std::string& path,
                                                                      const char* dataset) {
  std::map<std::vector<hsize_t>, std::vector<unsigned char>> out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, dataset, H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(space);
  hsize_t chunks = 0;
  EXPECT_GE(H5Dget_num_chunks(d, space, &chunks), 0);
  for (hsize_t i = 0; i < chunks; ++i) {
    std::vector<hsize_t> offset(std::size_t(rank), 0);
    unsigned mask = 0;
    haddr_t addr = 0;
    hsize_t size = 0;
    EXPECT_GE(H5Dget_chunk_info(d, space, i, offset.data(), &mask, &addr, &size), 0);
    std::vector<unsigned char> bytes(size);
    uint32_t read_mask = 0;
    EXPECT_GE(H5Dread_chunk(d, H5P_DEFAULT, offset.data(), &read_mask, bytes.data()), 0);
    EXPECT_EQ(read_mask, 0u);  // every filter applied
    out[offset] = std::move(bytes);
  }
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  return out;
}

// The writer filters the chunks of a whole dataset itself, on every thread, and hands them to
// HDF5 as they are stored: each chunk must be the bytes HDF5's own shuffle, deflate and Fletcher32
// make of it (a file written with H5Dwrite and the same creation properties), for chunks that
// hold a run of the slowest axis (a partial last one included) or of the second, with 1 and 2
// threads; and the values must read back through HDF5's filters, which check the checksum.
TEST_F(ValueFileTest, ChunksAreTheBytesHdf5sFiltersMake) {
  const std::vector<std::vector<int>> shapes = {{70, 60, 70}, {3, 200, 1000}};
  for (const std::vector<int>& shape : shapes) {
    ValueFileContents h;
    h.axes = {Axis{"a", "", 0, 1, shape[0], false}, Axis{"b", "", 0, 1, shape[1], false},
              Axis{"c", "", 0, 1, shape[2], false}};
    std::vector<float> v(static_cast<std::size_t>(shape[0]) * shape[1] * shape[2]);
    for (std::size_t i = 0; i < v.size(); ++i)
      v[i] = std::sin(0.0007f * static_cast<float>(i)) * 30.0f + static_cast<float>(i % 7);
    std::map<std::vector<hsize_t>, std::vector<unsigned char>> first;
    for (int threads : {1, 2}) {
      const int before = omp_get_max_threads();
      omp_set_num_threads(threads);
      const std::string path = file("chunks.h5");
      hjzones::write_value_file(path, h, FloatArrays{{"value", v}});
      omp_set_num_threads(before);
      EXPECT_EQ(hjzones::read_value_dataset(path, "value"), v);
      const auto ours = raw_chunks(path, "value");
      if (threads == 1) first = ours;
      EXPECT_EQ(ours, first) << "threads " << threads;

      // The same array through H5Dwrite, with the creation properties of our dataset.
      const std::string ref = file("chunks_hdf5.h5");
      const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      const hid_t d = H5Dopen2(f, "value", H5P_DEFAULT);
      const hid_t dcpl = H5Dget_create_plist(d), space = H5Dget_space(d);
      const hid_t g = H5Fcreate(ref.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      const hid_t e = H5Dcreate2(g, "value", H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
      ASSERT_GE(H5Dwrite(e, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
      H5Dclose(e), H5Fclose(g), H5Sclose(space), H5Pclose(dcpl), H5Dclose(d), H5Fclose(f);
      const auto theirs = raw_chunks(ref, "value");
      ASSERT_GE(theirs.size(), 2u) << "the test needs more than one chunk";
      EXPECT_EQ(ours, theirs) << shape[0] << " x " << shape[1] << " x " << shape[2];
    }
  }
}

TEST_F(ValueFileTest, ReadableWithH5py) {
  if (!have_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py is not available";
  const std::string path = file("h5py.h5");
  const std::vector<float> v = values_3d();
  hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", v}});
  const std::string script =
      "import sys, h5py\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "d = f['value']\n"
      "print(d.shape, d.dtype)\n"
      "print('%.9g' % float(d[4, 3, 5]))\n"
      "print(','.join(f.attrs['axis_names']), type(f.attrs['axis_names'][0]).__name__)\n"
      "print(f.attrs['format'], int(f.attrs['format_version']), int(f.attrs['rank']))\n"
      "print(list(f.attrs['points']), list(f.attrs['periodic']), float(f.attrs['time']))\n"
      "print(repr(f.attrs['upper'][2]), f.attrs['scheme'])\n";
  const std::string out = run("/usr/bin/python3 -c \"" + script + "\" '" + path + "' 2>&1");
  const std::string expected =
      "(11, 7, 8) float32\n"
      "435.25\n"  // value_at(4, 3, 5)
      "x,y,theta str\n"
      "hjzones-value 1 3\n"
      "[11, 7, 8] [0, 0, 1] 1.25\n"
      "3.141592653589793 weno5\n";
  EXPECT_EQ(out, expected);
  EXPECT_EQ(v[4 * 7 * 8 + 3 * 8 + 5], 435.25f);  // the documented index formula
}

// Files written by other tools with fixed-length strings, int32 points and float64 data.
TEST_F(ValueFileTest, ReadsFixedLengthStringsAndDoubleData) {
  if (!have_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py is not available";
  const std::string path = file("foreign.h5");
  const std::string script =
      "import sys, h5py, numpy as np\n"
      "f = h5py.File(sys.argv[1], 'w')\n"
      "a = f.attrs\n"
      "a['format'] = np.bytes_('hjzones-value')\n"
      "a['format_version'] = np.int32(1)\n"
      "a['rank'] = np.int64(2)\n"
      "a['axis_names'] = np.array([b'px', b'vx'])\n"
      "a['axis_units'] = np.array([b'm', b'm/s'])\n"
      "a['lower'] = np.array([-2.0, -1.0])\n"
      "a['upper'] = np.array([2.0, 1.0])\n"
      "a['points'] = np.array([5, 4], dtype=np.int32)\n"
      "a['periodic'] = np.array([0, 0], dtype=np.int8)\n"
      "a['time'] = 0.5\n"
      "a['note'] = np.bytes_('fixed')\n"
      "a['count'] = 3\n"
      "f['value'] = np.arange(20, dtype=np.float64).reshape(5, 4) / 4\n"
      "f['mask'] = np.zeros((5, 4), dtype=np.int8)\n";
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"" + script + "\" '" + path + "'").c_str()), 0);
  const ValueFileContents h = hjzones::read_value_file_header(path);
  expect_same_axes(h.axes,
                   {Axis{"px", "m", -2.0, 2.0, 5, false}, Axis{"vx", "m/s", -1.0, 1.0, 4, false}});
  EXPECT_EQ(h.time, 0.5);
  EXPECT_EQ(h.attributes, (std::map<std::string, std::string>{{"note", "fixed"}}));
  EXPECT_EQ(h.datasets, (std::vector<std::string>{"value"}));  // the int8 'mask' is not listed
  const std::vector<float> v = hjzones::read_value_dataset(path, "value");
  ASSERT_EQ(v.size(), 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(v[i], i / 4.0f);
}

TEST_F(ValueFileTest, WrongArraySizeNamesDatasetAndCount) {
  const std::string path = file("wrong.h5");
  const std::vector<float> good = values_3d();
  const std::vector<float> bad(615);
  const std::string msg = message_of([&] {
    hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", good}, {"baseline", bad}});
  });
  EXPECT_NE(msg.find("'baseline'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("615"), std::string::npos) << msg;
  EXPECT_NE(msg.find("616"), std::string::npos) << msg;  // 11 * 7 * 8
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_THROW(hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", bad}}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(ValueFileTest, InvalidArgumentsAreRejected) {
  const std::string path = file("invalid.h5");
  const std::vector<float> v = values_3d();
  for (const std::string& reserved : hjzones::reserved_value_file_attributes()) {
    ValueFileContents h = header_3d();
    h.attributes[reserved] = "x";
    const std::string msg = message_of([&] {
      hjzones::write_value_file(path, h, FloatArrays{{"value", v}});
    });
    EXPECT_NE(msg.find("'" + reserved + "'"), std::string::npos) << msg;
    EXPECT_THROW(hjzones::write_value_file(path, h, FloatArrays{{"value", v}}),
                 std::invalid_argument);
  }
  const ValueFileContents h = header_3d();
  EXPECT_THROW(hjzones::write_value_file(path, h, FloatArrays{}), std::invalid_argument);
  EXPECT_THROW(hjzones::write_value_file(path, h, FloatArrays{{"", v}}), std::invalid_argument);
  EXPECT_THROW(hjzones::write_value_file(path, h, FloatArrays{{"a/b", v}}), std::invalid_argument);
  EXPECT_THROW(hjzones::write_value_file(path, h, FloatArrays{{"value", v}, {"value", v}}),
               std::invalid_argument);
  ValueFileContents bad_axes = h;
  bad_axes.axes[1].points = 2;
  EXPECT_THROW(hjzones::write_value_file(path, bad_axes, FloatArrays{{"value", v}}),
               std::invalid_argument);
  ValueFileContents bad_time = h;
  bad_time.time = std::nan("");
  EXPECT_THROW(hjzones::write_value_file(path, bad_time, FloatArrays{{"value", v}}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(ValueFileTest, FailedWriteLeavesExistingFileUnchanged) {
  const std::string path = file("keep.h5");
  const std::vector<float> v = values_3d();
  hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", v}});
  const std::string before = slurp(path);
  ASSERT_FALSE(before.empty());
  const std::vector<float> short_array(10);
  EXPECT_THROW(hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", short_array}}),
               std::invalid_argument);
  EXPECT_EQ(slurp(path), before);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_EQ(hjzones::read_value_dataset(path, "value"), v);
}

TEST_F(ValueFileTest, IoFailuresNamePathAndRemoveTemporary) {
  const std::vector<float> v = values_3d();
  // The directory does not exist: refused before anything is written, naming it.
  const std::string nodir = file("missing/dir/zone.h5");
  std::string msg = message_of([&] {
    hjzones::write_value_file(nodir, header_3d(), FloatArrays{{"value", v}});
  });
  EXPECT_NE(msg.find(file("missing/dir") + "' does not exist"), std::string::npos) << msg;
  EXPECT_THROW(hjzones::write_value_file(nodir, header_3d(), FloatArrays{{"value", v}}),
               std::invalid_argument);
  // The target is a directory, or a device: refused, never renamed onto.
  const std::string target = file("occupied");
  fs::create_directories(fs::path(target) / "child");
  msg = message_of([&] {
    hjzones::write_value_file(target, header_3d(), FloatArrays{{"value", v}});
  });
  EXPECT_NE(msg.find(target + "': is a directory"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(target + ".tmp"));
  EXPECT_TRUE(fs::is_directory(fs::path(target) / "child"));
  msg = message_of([&] {
    hjzones::write_value_file("/dev/null", header_3d(), FloatArrays{{"value", v}});
  });
  EXPECT_NE(msg.find("not a regular file"), std::string::npos) << msg;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

// A write that runs out of room (a 64 KiB file-size limit, SIGXFSZ ignored, in a child process)
// fails with an error naming the file and the cause; the process then exits normally (HDF5 1.10
// used to crash in its exit handlers after the failed H5Fclose), the temporary file is gone and the
// existing file is unchanged.
TEST_F(ValueFileTest, WriteBeyondFileSizeLimitFailsAndExitsCleanly) {
  const std::string path = file("limited.h5");
  hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", values_3d()}});
  const std::string before = slurp(path);
  ValueFileContents h;
  h.axes = {Axis{"x", "", 0, 1, 512, false}, Axis{"y", "", 0, 1, 512, false}};
  const std::vector<float> big = random_bits(512 * 512);  // 1 MiB
  const int status = run_in_child([&] {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit{};
    if (::getrlimit(RLIMIT_FSIZE, &limit) != 0) return 10;
    limit.rlim_cur = 64 * 1024;
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return 10;
    try {
      hjzones::write_value_file(path, h, FloatArrays{{"value", big}});
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      std::fprintf(stderr, "child: %s\n", msg.c_str());
      if (msg.find(path) == std::string::npos) return 12;
      if (msg.find("File too large") == std::string::npos) return 13;
      if (fs::exists(path + ".tmp")) return 14;
      if (H5Fget_obj_count(static_cast<hid_t>(H5F_OBJ_ALL), H5F_OBJ_ALL) != 0) return 15;
      return 0;  // the expected error
    }
    return 11;  // no error
  });
  ASSERT_TRUE(WIFEXITED(status)) << "the child " << describe_wait_status(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the child " << describe_wait_status(status);
  EXPECT_EQ(slurp(path), before);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_EQ(hjzones::read_value_dataset(path, "value"), values_3d());
}

// A stale temporary that is a symbolic or a hard link to another file: that file is left as it
// was (the temporary used to be opened with O_TRUNC through the link), and the write succeeds.
TEST_F(ValueFileTest, StaleTemporaryLinkIsReplacedNotFollowed) {
  const std::string path = file("zone.h5");
  const std::string precious = file("precious.txt");
  std::ofstream(precious) << "keep me\n";
  for (const bool symbolic : {true, false}) {
    if (symbolic) {
      fs::create_symlink(precious, path + ".tmp");
    } else {
      fs::create_hard_link(precious, path + ".tmp");
    }
    hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", values_3d()}});
    EXPECT_TRUE(slurp(precious) == "keep me\n") << (symbolic ? "symbolic" : "hard") << " link";
    EXPECT_FALSE(fs::is_symlink(path));
    EXPECT_FALSE(fs::exists(path + ".tmp"));
    EXPECT_EQ(hjzones::read_value_dataset(path, "value"), values_3d());
  }
}

TEST_F(ValueFileTest, ReadErrorsNameFileAndAttribute) {
  const std::string missing = file("nothere.h5");
  std::string msg = message_of([&] { hjzones::read_value_file_header(missing); });
  EXPECT_NE(msg.find(missing), std::string::npos) << msg;
  EXPECT_THROW(hjzones::read_value_dataset(missing, "value"), std::runtime_error);

  const std::string text = file("text.h5");
  std::ofstream(text) << "not hdf5\n";
  msg = message_of([&] { hjzones::read_value_file_header(text); });
  EXPECT_NE(msg.find(text + ": not an HDF5 file"), std::string::npos) << msg;

  // A file with only a 'baseline' dataset: asking for 'value' names both.
  const std::string nov = file("novalue.h5");
  const std::vector<float> v = values_3d();
  hjzones::write_value_file(nov, header_3d(), FloatArrays{{"baseline", v}});
  msg = message_of([&] { hjzones::read_value_dataset(nov, "value"); });
  EXPECT_NE(msg.find(nov), std::string::npos) << msg;
  EXPECT_NE(msg.find("'value'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("baseline"), std::string::npos) << msg;
  EXPECT_THROW(hjzones::read_value_dataset(nov, "value"), std::runtime_error);

  // Remove the 'points' attribute with the plain HDF5 API.
  const std::string nop = file("nopoints.h5");
  hjzones::write_value_file(nop, header_3d(), FloatArrays{{"value", v}});
  hid_t f = H5Fopen(nop.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  ASSERT_GE(H5Adelete(f, "points"), 0);
  H5Fclose(f);
  msg = message_of([&] { hjzones::read_value_file_header(nop); });
  EXPECT_NE(msg.find(nop + ": attribute 'points'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;

  // An HDF5 file that is not a value file at all.
  const std::string empty = file("empty.h5");
  f = H5Fcreate(empty.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  msg = message_of([&] { hjzones::read_value_file_header(empty); });
  EXPECT_NE(msg.find(empty + ": attribute 'format'"), std::string::npos) << msg;
}

// `points` is int64 in the file but an int in memory: values outside [3, INT_MAX] are rejected
// with the axis named (not truncated).
TEST_F(ValueFileTest, PointsOutsideTheIntRangeNameTheAxis) {
  const std::string path = file("points.h5");
  for (const std::int64_t bad : {std::int64_t{3000000000}, std::int64_t{1} << 40, std::int64_t{2},
                                 std::int64_t{0}, std::int64_t{-7}}) {
    hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", values_3d()}});
    replace_int64s(path, "points", {11, bad, 8});
    const std::string msg = message_of([&] { hjzones::read_value_file_header(path); });
    expect_contains(msg, {path + ": attribute 'points'", "axis 'y'", fmt::format("{}", bad),
                          "[3, 2147483647]"});
    EXPECT_THROW(hjzones::read_value_file_header(path), std::runtime_error);
  }
}

TEST_F(ValueFileTest, PointCountOverflowingInt64IsRejected) {
  const std::string path = file("overflow.h5");
  std::vector<Axis> axes;
  for (int k = 0; k < 7; ++k) axes.push_back(Axis{fmt::format("a{}", k), "", 0, 1, 3, false});
  write_zeros(path, axes);
  replace_int64s(path, "points", std::vector<std::int64_t>(7, 2147483647));  // 2^217 in all
  const std::string msg = message_of([&] { hjzones::read_value_file_header(path); });
  expect_contains(msg, {path + ": attribute 'points'", "overflows"});
  EXPECT_THROW(hjzones::read_value_file_header(path), std::runtime_error);
}

// A small file can declare a dataset of 10^12 points (chunked, never written): the header reads,
// but reading the dataset is refused before anything is allocated, with the sizes in GiB.
TEST_F(ValueFileTest, DatasetLargerThanPhysicalMemoryIsRefused) {
  const std::string path = file("huge.h5");
  std::vector<Axis> axes;
  for (const char* name : {"a", "b", "c", "d"}) axes.push_back(Axis{name, "", 0, 1, 3, false});
  write_zeros(path, axes);
  replace_int64s(path, "points", {1000, 1000, 1000, 1000});
  replace_with_unwritten_dataset(path, "value", {1000, 1000, 1000, 1000});
  ASSERT_LT(fs::file_size(path), 1u << 20);
  const ValueFileContents h = hjzones::read_value_file_header(path);
  EXPECT_EQ(hjzones::point_count(h.axes), 1000000000000);
  const std::string msg = message_of([&] { hjzones::read_value_dataset(path, "value"); });
  expect_contains(
      msg, {path + ": dataset 'value'", "1000000000000 values", "3725.3 GiB", "physical memory"});
  EXPECT_THROW(hjzones::read_value_dataset(path, "value"), std::runtime_error);
}

#if !defined(__SANITIZE_ADDRESS__)
// A dataset that fits the machine but not the memory the process may have: the failed allocation
// is reported with the file, the dataset and the size (instead of a bare std::bad_alloc). The child
// process limits its address space to what it has now plus 256 MiB and reads 1 GiB.
TEST_F(ValueFileTest, FailedAllocationNamesFileAndDataset) {
  const std::string path = file("big.h5");
  write_zeros(path, {Axis{"a", "", 0, 1, 1024, false}, Axis{"b", "", 0, 1, 1024, false},
                     Axis{"c", "", 0, 1, 3, false}});
  replace_int64s(path, "points", {1024, 1024, 256});
  replace_with_unwritten_dataset(path, "value", {1024, 1024, 256});
  const int status = run_in_child([&] {
    std::ifstream statm("/proc/self/statm");
    long pages = 0;
    if (!(statm >> pages)) return 10;
    rlimit limit{};
    if (::getrlimit(RLIMIT_AS, &limit) != 0) return 10;
    limit.rlim_cur = static_cast<rlim_t>(pages) * ::sysconf(_SC_PAGESIZE) + (rlim_t{256} << 20);
    if (::setrlimit(RLIMIT_AS, &limit) != 0) return 10;
    try {
      hjzones::read_value_dataset(path, "value");
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      std::fprintf(stderr, "child: %s\n", msg.c_str());
      return msg.find(path + ": dataset 'value'") != std::string::npos &&
                     msg.find("GiB") != std::string::npos
                 ? 0
                 : 12;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
      return 13;
    }
    return 11;
  });
  ASSERT_TRUE(WIFEXITED(status)) << "the child " << describe_wait_status(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the child " << describe_wait_status(status);
}
#endif

// The rules of validate_axes, checked by the reader on files edited with the plain HDF5 API: the
// message names the file, the attribute, the axis and the rule.
TEST_F(ValueFileTest, AxisNamesMustBeNonEmptyAndUnique) {
  const std::string path = file("names.h5");
  hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", values_3d()}});
  replace_strings(path, "axis_names", {"x", "y", "x"});
  std::string msg = message_of([&] { hjzones::read_value_file_header(path); });
  expect_contains(msg, {path + ": attribute 'axis_names' has 'x' twice", "unique"});
  EXPECT_THROW(hjzones::read_value_file_header(path), std::runtime_error);
  replace_strings(path, "axis_names", {"x", "", "theta"});
  msg = message_of([&] { hjzones::read_value_file_header(path); });
  expect_contains(msg, {path + ": attribute 'axis_names' entry 1 is empty"});
  EXPECT_THROW(hjzones::read_value_dataset(path, "value"), std::runtime_error);
}

// The writer never writes a file the reader would refuse.
TEST_F(ValueFileTest, WriterRejectsDuplicateAxisNames) {
  const std::string path = file("dup.h5");
  ValueFileContents h = header_3d();
  h.axes[2].name = "x";
  const std::string msg = message_of([&] {
    hjzones::write_value_file(path, h, FloatArrays{{"value", values_3d()}});
  });
  expect_contains(msg, {path, "'x'", "unique"});
  EXPECT_THROW(hjzones::write_value_file(path, h, FloatArrays{{"value", values_3d()}}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(ValueFileTest, AxisBoundsMustBeFiniteAndIncreasing) {
  const std::string path = file("bounds.h5");
  const double inf = std::numeric_limits<double>::infinity();
  const double pi = std::numbers::pi;
  struct Case {
    const char* attribute;
    std::vector<double> values;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"lower", {-1, std::nan(""), -pi}, {": attribute 'lower' of axis 'y' is nan", "finite"}},
      {"lower", {-inf, 0, -pi}, {": attribute 'lower' of axis 'x' is -inf", "finite"}},
      {"upper", {1, 3, inf}, {": attribute 'upper' of axis 'theta' is inf", "finite"}},
      {"upper", {1, 0, pi}, {": attribute 'upper' of axis 'y' (0)", "greater than", "'lower' (0)"}},
      {"upper", {1, 3, -4}, {": attribute 'upper' of axis 'theta' (-4)", "greater than"}},
  };
  for (const Case& c : cases) {
    hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", values_3d()}});
    replace_doubles(path, c.attribute, c.values);
    const std::string msg = message_of([&] { hjzones::read_value_file_header(path); });
    EXPECT_EQ(msg.find(path + c.expected[0]), 0u) << msg;
    expect_contains(msg, c.expected);
    EXPECT_THROW(hjzones::read_value_file_header(path), std::runtime_error);
  }
}

TEST_F(ValueFileTest, TimeMustBeFinite) {
  const std::string path = file("time.h5");
  for (const double t : {std::numeric_limits<double>::infinity(), std::nan("")}) {
    hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", values_3d()}});
    replace_attribute(path, "time", H5T_NATIVE_DOUBLE, &t, 1, true);
    const std::string msg = message_of([&] { hjzones::read_value_file_header(path); });
    expect_contains(msg, {path + ": attribute 'time'", "not finite"});
    EXPECT_THROW(hjzones::read_value_file_header(path), std::runtime_error);
  }
}

// Where the first chunk of `dataset` is stored in the file: {address, size}.
std::pair<haddr_t, hsize_t> first_chunk(const std::string& path, const std::string& dataset) {
  std::pair<haddr_t, hsize_t> where{HADDR_UNDEF, 0};
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  std::vector<hsize_t> offset(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  unsigned mask = 0;
  if (H5Dget_chunk_info(d, space, 0, offset.data(), &mask, &where.first, &where.second) < 0)
    where = {HADDR_UNDEF, 0};
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  return where;
}

// Inverts `count` bytes of `path` at `offset`.
void flip_bytes(const std::string& path, std::uint64_t offset, std::size_t count) {
  std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
  std::vector<char> bytes(count);
  io.seekg(static_cast<std::streamoff>(offset));
  io.read(bytes.data(), static_cast<std::streamsize>(count));
  for (char& c : bytes) c = static_cast<char>(~c);
  io.seekp(static_cast<std::streamoff>(offset));
  io.write(bytes.data(), static_cast<std::streamsize>(count));
  ASSERT_TRUE(io.good()) << path;
}

// A damaged chunk is detected when read (the Fletcher32 checksum), never returned as data. Random
// bits do not compress, so deflate leaves the chunk as it is and nothing else would notice.
TEST_F(ValueFileTest, CorruptedChunkIsDetected) {
  const std::string path = file("corrupt.h5");
  ValueFileContents h;
  h.axes = {Axis{"x", "", 0, 1, 256, false}, Axis{"y", "", 0, 1, 256, false}};  // one chunk
  const std::vector<float> v = random_bits(256 * 256);
  hjzones::write_value_file(path, h, FloatArrays{{"value", v}});
  const auto [address, size] = first_chunk(path, "value");
  ASSERT_NE(address, HADDR_UNDEF);
  ASSERT_GE(size, 256u * 256u * 4u);  // stored uncompressed
  flip_bytes(path, address + size / 2, 16);
  const std::string msg = message_of([&] { hjzones::read_value_dataset(path, "value"); });
  expect_contains(msg, {path + ": dataset 'value': cannot read", "Fletcher32"});
  EXPECT_THROW(hjzones::read_value_dataset(path, "value"), std::runtime_error);
  EXPECT_NO_THROW(hjzones::read_value_file_header(path));  // the damage is in the data only
}

TEST_F(ValueFileTest, DatasetOfWrongRankIsReported) {
  ValueFileContents h;
  h.axes = {Axis{"x", "m", 0, 1, 4, false}, Axis{"y", "m", 0, 1, 5, false}};
  const std::vector<float> v(20, 1.0f);
  const std::string path = file("zone.h5");
  hjzones::write_value_file(path, h, FloatArrays{{"value", v}});
  // Add a float dataset of rank 3 with the plain HDF5 API.
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hsize_t dims[3] = {4, 5, 2};
  hid_t space = H5Screate_simple(3, dims, nullptr);
  hid_t d = H5Dcreate2(f, "extra", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(f);
  const std::string msg = message_of([&] { hjzones::read_value_file_header(path); });
  EXPECT_EQ(msg, path + ": attribute 'points' has 2 entries, dataset 'extra' has rank 3");
}

TEST_F(ValueFileTest, ConcurrentWritesAndReads) {
  const std::vector<float> v = values_3d();
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      const std::string path = file(fmt::format("thread{}.h5", t));
      for (int round = 0; round < 5; ++round) {
        hjzones::write_value_file(path, header_3d(), FloatArrays{{"value", v}});
        if (hjzones::read_value_dataset(path, "value") == v) ++ok;
      }
    });
  }
  for (std::thread& th : threads) th.join();
  EXPECT_EQ(ok.load(), 20);
}

}  // namespace
