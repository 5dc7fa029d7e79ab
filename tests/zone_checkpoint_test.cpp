#include "hjzones/zone_checkpoint.hpp"
#include "doc_snippets.hpp"

#include <hdf5.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "hjzones/value_file.hpp"

namespace fs = std::filesystem;
using hjzones::Axis;
using hjzones::ZoneCheckpoint;

namespace {

class ZoneCheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("hjzones_checkpoint_{}_{}_{}", ::getpid(), counter++, info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "zone.h5.checkpoint").string();
  }
  void TearDown() override {
    EXPECT_EQ(H5Fget_obj_count(static_cast<hid_t>(H5F_OBJ_ALL), H5F_OBJ_ALL), 0);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path dir_;
  std::string path_;
};

const std::map<std::string, std::string>& identity() {
  static const std::map<std::string, std::string> m = {
      {"scenario", "[scenario]\nmaneuver = \"turn\"  # θ in rad\n"},
      {"method", "sweep"},
      {"program_version", "hjzones test"}};
  return m;
}

// A sweep checkpoint on a 5 x 4 x 6 grid (theta periodic) at a time that is not a round number.
ZoneCheckpoint checkpoint() {
  ZoneCheckpoint c;
  c.phase = "sweep";
  c.sweep_index = 2;
  c.time = 0.7312345678901234;
  c.axes = {Axis{"x", "m", -1.0, 1.0, 5, false}, Axis{"y", "m", 0.0, 3.0, 4, false},
            Axis{"theta", "rad", -std::numbers::pi, std::numbers::pi, 6, true}};
  for (int i = 0; i < 120; ++i) {
    c.current.push_back(0.5f * static_cast<float>(i) - 7.0f);
    c.zone.push_back(static_cast<float>(i % 7) - 3.0f);
  }
  return c;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

std::string checksum_error(const std::string& path) {
  return path +
         ": checkpoint checksum mismatch: the file was modified or damaged; delete it or run "
         "without --resume";
}

// Replaces (or adds) an attribute of `/` with the plain HDF5 API.
void replace_attribute(const std::string& path, const std::string& name, hid_t type,
                       const void* data, hsize_t count, bool scalar) {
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

void replace_string(const std::string& path, const std::string& name, const std::string& value) {
  const char* pointer = value.c_str();
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  replace_attribute(path, name, type, &pointer, 1, true);
  H5Tclose(type);
}

void delete_attribute(const std::string& path, const std::string& name) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << path;
  EXPECT_GE(H5Adelete(f, name.c_str()), 0) << name;
  H5Fclose(f);
}

TEST_F(ZoneCheckpointTest, RoundTripIsExact) {
  const ZoneCheckpoint c = checkpoint();
  hjzones::write_zone_checkpoint(path_, c, identity());
  const ZoneCheckpoint r = hjzones::read_zone_checkpoint(path_, identity());
  EXPECT_EQ(r.phase, c.phase);
  EXPECT_EQ(r.sweep_index, c.sweep_index);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r.time), std::bit_cast<std::uint64_t>(c.time));
  ASSERT_EQ(r.axes.size(), 3u);
  EXPECT_EQ(r.axes[2].name, "theta");
  EXPECT_TRUE(r.axes[2].periodic);
  EXPECT_EQ(r.current, c.current);
  EXPECT_EQ(r.zone, c.zone);
}

// `time` edited in place with H5Aopen + H5Awrite (what h5py's attrs.modify does): the resume used
// to continue silently from the wrong time.
TEST_F(ZoneCheckpointTest, EditedTimeIsDetected) {
  hjzones::write_zone_checkpoint(path_, checkpoint(), identity());
  const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t a = H5Aopen(f, "time", H5P_DEFAULT);
  ASSERT_GE(a, 0);
  const double edited = std::nextafter(0.7312345678901234, 1.0);  // one bit differs
  ASSERT_GE(H5Awrite(a, H5T_NATIVE_DOUBLE, &edited), 0);
  H5Aclose(a);
  H5Fclose(f);
  EXPECT_EQ(message_of([&] { hjzones::read_zone_checkpoint(path_, identity()); }),
            checksum_error(path_));
  EXPECT_THROW(hjzones::read_zone_checkpoint(path_, identity()), std::runtime_error);
}

// Every other input of the resume besides the arrays is covered too.
TEST_F(ZoneCheckpointTest, EditedAxesPhaseAndIdentityAreDetected) {
  const std::vector<std::function<void()>> edits = {
      [&] {
        const std::vector<double> upper = {1.0, std::nextafter(3.0, 4.0), std::numbers::pi};
        replace_attribute(path_, "upper", H5T_NATIVE_DOUBLE, upper.data(), 3, false);
      },
      [&] {
        const std::vector<double> lower = {-1.0, -0.0, -std::numbers::pi};  // the sign bit of 0
        replace_attribute(path_, "lower", H5T_NATIVE_DOUBLE, lower.data(), 3, false);
      },
      [&] {
        const std::vector<std::uint8_t> periodic = {0, 0, 0};
        replace_attribute(path_, "periodic", H5T_NATIVE_UINT8, periodic.data(), 3, false);
      },
      [&] { replace_string(path_, "checkpoint_phase", "baseline"); },
      [&] { replace_string(path_, "checkpoint_sweep_index", "3"); },
      [&] { replace_string(path_, "method", "fused"); },
      [&] { replace_string(path_, "note", "added later"); },
  };
  for (std::size_t i = 0; i < edits.size(); ++i) {
    hjzones::write_zone_checkpoint(path_, checkpoint(), identity());
    edits[i]();
    std::map<std::string, std::string> expected = identity();
    if (i == 5) expected["method"] = "fused";  // the identity matches the edited file
    EXPECT_EQ(message_of([&] { hjzones::read_zone_checkpoint(path_, expected); }),
              checksum_error(path_))
        << "edit " << i;
  }
}

TEST_F(ZoneCheckpointTest, SweepIndexIsParsedStrictly) {
  for (const std::string bad : {"abc", "12x", "-1", "", " 3", "+3", "99999999999", "3.0"}) {
    hjzones::write_zone_checkpoint(path_, checkpoint(), identity());
    replace_string(path_, "checkpoint_sweep_index", bad);
    const std::string msg = message_of([&] { hjzones::read_zone_checkpoint(path_, identity()); });
    EXPECT_EQ(msg.find(path_ + ": attribute 'checkpoint_sweep_index' is '" + bad + "'"), 0u) << msg;
    EXPECT_NE(msg.find("integer >= 0"), std::string::npos) << msg;
    EXPECT_THROW(hjzones::read_zone_checkpoint(path_, identity()), std::runtime_error);
  }
}

TEST_F(ZoneCheckpointTest, MissingChecksumIsRefused) {
  hjzones::write_zone_checkpoint(path_, checkpoint(), identity());
  delete_attribute(path_, "checkpoint_checksum");
  const std::string msg = message_of([&] { hjzones::read_zone_checkpoint(path_, identity()); });
  EXPECT_EQ(msg.find(path_ + ": attribute 'checkpoint_checksum' is missing"), 0u) << msg;
  EXPECT_NE(msg.find("run without --resume"), std::string::npos) << msg;
}

// An intact checkpoint of another run still says which identity attribute differs.
TEST_F(ZoneCheckpointTest, DifferentIdentityIsNamed) {
  hjzones::write_zone_checkpoint(path_, checkpoint(), identity());
  std::map<std::string, std::string> other = identity();
  other["method"] = "fused";
  const std::string msg = message_of([&] { hjzones::read_zone_checkpoint(path_, other); });
  EXPECT_NE(msg.find(path_ + ": the checkpoint was written for a different 'method'"),
            std::string::npos)
      << msg;
}

TEST_F(ZoneCheckpointTest, WriterRejectsReservedIdentityAndNegativeSweepIndex) {
  for (const char* key : {"checkpoint_phase", "checkpoint_sweep_index", "checkpoint_checksum"}) {
    std::map<std::string, std::string> bad = identity();
    bad[key] = "x";
    const std::string msg =
        message_of([&] { hjzones::write_zone_checkpoint(path_, checkpoint(), bad); });
    EXPECT_NE(msg.find(fmt::format("'{}'", key)), std::string::npos) << msg;
    EXPECT_THROW(hjzones::write_zone_checkpoint(path_, checkpoint(), bad), std::invalid_argument);
  }
  ZoneCheckpoint c = checkpoint();
  c.sweep_index = -1;
  EXPECT_THROW(hjzones::write_zone_checkpoint(path_, c, identity()), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path_));
}

// Bytes flipped inside the stored chunk of 'current' (random bits: one uncompressed chunk) are
// caught by the Fletcher32 checksum.
TEST_F(ZoneCheckpointTest, CorruptedArrayIsDetected) {
  ZoneCheckpoint c = checkpoint();
  c.axes = {Axis{"x", "m", -1.0, 1.0, 256, false}, Axis{"y", "m", 0.0, 3.0, 128, false}};
  c.current.resize(256 * 128);
  std::uint64_t state = 12345;
  for (float& v : c.current) {
    state = state * 6364136223846793005u + 1442695040888963407u;
    v = std::bit_cast<float>(static_cast<std::uint32_t>(state >> 32));
  }
  c.zone.assign(c.current.size(), 1.0f);
  hjzones::write_zone_checkpoint(path_, c, identity());
  haddr_t address = HADDR_UNDEF;
  hsize_t size = 0;
  {
    const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "current", H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    hsize_t offset[2];
    unsigned mask = 0;
    EXPECT_GE(H5Dget_chunk_info(d, space, 0, offset, &mask, &address, &size), 0);
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
  }
  ASSERT_NE(address, HADDR_UNDEF);
  ASSERT_GE(size, 256u * 128u * 4u);
  {
    std::fstream io(path_, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(address + size / 2));
    io.write("\x01\x02\x03\x04\x05\x06\x07\x08", 8);
    ASSERT_TRUE(io.good());
  }
  const std::string msg = message_of([&] { hjzones::read_zone_checkpoint(path_, identity()); });
  EXPECT_EQ(msg.find(path_ + ": dataset 'current': cannot read"), 0u) << msg;
  EXPECT_NE(msg.find("Fletcher32"), std::string::npos) << msg;
}

// The checksum is the CRC-32 of the serialisation docs/file-format.md describes, recomputed here
// from the header alone.
TEST_F(ZoneCheckpointTest, ChecksumFollowsTheDocumentedSerialisation) {
  hjzones::write_zone_checkpoint(path_, checkpoint(), identity());
  const hjzones::ValueFileContents h = hjzones::read_value_file_header(path_);
  auto field = [](const std::string& s) { return fmt::format("{}:{}", s.size(), s); };
  auto bits = [](double x) { return fmt::format("{:016x}", std::bit_cast<std::uint64_t>(x)); };
  std::string text = "hjzones-checkpoint-checksum 1\n";
  for (const auto& [name, value] : h.attributes)  // std::map: byte order of the names
    if (name != "checkpoint_checksum")
      text += fmt::format("attribute {} {}\n", field(name), field(value));
  text += fmt::format("time {}\n", bits(h.time));
  for (const Axis& a : h.axes)
    text += fmt::format("axis {} {} {} {} {}\n", field(a.name), a.points, bits(a.lower),
                        bits(a.upper), a.periodic ? 1 : 0);
  const auto crc = crc32_z(crc32_z(0, nullptr, 0),
                           reinterpret_cast<const unsigned char*>(text.data()), text.size());
  ASSERT_EQ(h.attributes.count("checkpoint_checksum"), 1u);
  EXPECT_EQ(h.attributes.at("checkpoint_checksum"), fmt::format("{:08x}", crc));
  EXPECT_NE(text.find("attribute 16:checkpoint_phase 5:sweep\n"), std::string::npos) << text;
  EXPECT_NE(text.find("time 3fe7664609595e63\n"), std::string::npos) << text;
}

// The Python snippet in docs/file-format.md recomputes the checksum (with h5py, as a user would).
TEST_F(ZoneCheckpointTest, DocumentedPythonSnippetRecomputesTheChecksum) {
  using namespace hjzones::test_fixtures;
  if (!python_with_h5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py is not available";
  const std::string snippet =
      python_snippet(HJZONES_DOCS_DIR "/file-format.md", "# checkpoint_checksum");
  ASSERT_FALSE(snippet.empty());
  hjzones::write_zone_checkpoint(path_, checkpoint(), identity());
  const std::string stored =
      hjzones::read_value_file_header(path_).attributes.at("checkpoint_checksum");
  const std::string out =
      run_python(snippet + "import sys\nprint(checkpoint_checksum(sys.argv[1]))\n",
                 (dir_ / "checksum.py").string(), path_);
  EXPECT_EQ(out, stored + "\n");
}

}  // namespace
