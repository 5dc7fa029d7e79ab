#include "hdf5_write_driver.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <new>
#include <system_error>
#include <vector>

#include <fmt/format.h>

namespace hjzones::h5 {

std::string WriteErrors::message() const {
  return fmt::format("{} failed: {}", operation,
                     std::error_code(error, std::generic_category()).message());
}

namespace {

// What H5Pset_driver copies into the property list and the open callback gets back.
struct DriverInfo {
  WriteErrors* errors;
};

// Metadata written after the first failure, kept so that reads return it.
struct Kept {
  haddr_t addr;
  std::vector<unsigned char> bytes;
};

struct State {
  int fd = -1;
  haddr_t eoa = 0;
  haddr_t eof = 0;  // the file's size as HDF5 sees it (dropped writes included)
  WriteErrors* errors = nullptr;
  std::vector<Kept> kept;
};

// HDF5 hands the driver back the H5FD_t it returned from `open`: it must come first.
struct File {
  H5FD_t pub;
  State* state;
};

State& state_of(const H5FD_t* f) {
  return *reinterpret_cast<const File*>(f)->state;
}

void record(WriteErrors& errors, int error, const char* operation) {
  if (errors.failed()) return;
  errors.error = error != 0 ? error : EIO;
  errors.operation = operation;
}

H5FD_t* open_file(const char* name, unsigned flags, hid_t fapl, haddr_t) {
  const auto* info = static_cast<const DriverInfo*>(H5Pget_driver_info(fapl));
  if (info == nullptr || info->errors == nullptr) return nullptr;
  int oflags = (flags & H5F_ACC_RDWR) ? O_RDWR : O_RDONLY;
  // Only new files: never truncate an existing one, nor follow a symbolic link.
  if (flags & H5F_ACC_CREAT) oflags |= O_CREAT | O_EXCL | O_NOFOLLOW;
  const int fd = ::open(name, oflags | O_CLOEXEC, 0666);
  if (fd < 0) {
    record(*info->errors, errno, "open");
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    record(*info->errors, errno, "open");
    ::close(fd);
    return nullptr;
  }
  File* file = new (std::nothrow) File{};
  State* state = new (std::nothrow) State{};
  if (file == nullptr || state == nullptr) {
    record(*info->errors, ENOMEM, "open");
    delete file;
    delete state;
    ::close(fd);
    return nullptr;
  }
  state->fd = fd;
  state->eof = static_cast<haddr_t>(st.st_size);
  state->errors = info->errors;
  file->state = state;
  return &file->pub;
}

herr_t close_file(H5FD_t* f) {
  File* file = reinterpret_cast<File*>(f);
  State* state = file->state;
  if (::close(state->fd) != 0) record(*state->errors, errno, "close");
  delete state;
  delete file;
  return 0;
}

herr_t query(const H5FD_t*, unsigned long* flags) {
  if (flags != nullptr)
    *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
             H5FD_FEAT_AGGREGATE_SMALLDATA;
  return 0;
}

haddr_t get_eoa(const H5FD_t* f, H5FD_mem_t) {
  return state_of(f).eoa;
}

herr_t set_eoa(H5FD_t* f, H5FD_mem_t, haddr_t addr) {
  state_of(f).eoa = addr;
  return 0;
}

haddr_t get_eof(const H5FD_t* f, H5FD_mem_t) {
  return state_of(f).eof;
}

herr_t read(H5FD_t* f, H5FD_mem_t, hid_t, haddr_t addr, size_t size, void* buffer) {
  State& s = state_of(f);
  auto* out = static_cast<unsigned char*>(buffer);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(s.fd, out + done, std::min<std::size_t>(size - done, 1u << 30),
                              static_cast<off_t>(addr + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      record(*s.errors, errno, "read");
      return -1;
    }
    if (n == 0) break;  // past the end of the file: zeros, as with sec2
    done += static_cast<std::size_t>(n);
  }
  std::memset(out + done, 0, size - done);
  for (const Kept& k : s.kept) {  // in write order: later writes win
    const haddr_t begin = std::max(addr, k.addr);
    const haddr_t end = std::min<haddr_t>(addr + size, k.addr + k.bytes.size());
    if (begin < end)
      std::memcpy(out + (begin - addr), k.bytes.data() + (begin - k.addr), end - begin);
  }
  return 0;
}

herr_t write(H5FD_t* f, H5FD_mem_t type, hid_t, haddr_t addr, size_t size, const void* buffer) {
  State& s = state_of(f);
  const auto* in = static_cast<const unsigned char*>(buffer);
  std::size_t done = 0;
  while (!s.errors->failed() && done < size) {
    const ssize_t n = ::pwrite(s.fd, in + done, std::min<std::size_t>(size - done, 1u << 30),
                               static_cast<off_t>(addr + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      record(*s.errors, n < 0 ? errno : ENOSPC, "write");
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (s.errors->failed() && type != H5FD_MEM_DRAW) {
    try {
      s.kept.push_back(Kept{addr, std::vector<unsigned char>(in, in + size)});
    } catch (const std::bad_alloc&) {  // the write has failed already: reads may see stale bytes
    }
  }
  s.eof = std::max<haddr_t>(s.eof, addr + size);
  return 0;
}

herr_t truncate(H5FD_t* f, hid_t, hbool_t) {
  State& s = state_of(f);
  if (s.eoa == s.eof) return 0;
  if (!s.errors->failed() && ::ftruncate(s.fd, static_cast<off_t>(s.eoa)) != 0)
    record(*s.errors, errno, "truncate");
  s.eof = s.eoa;
  return 0;
}

H5FD_class_t make_class() {
  H5FD_class_t c{};
#ifdef H5FD_CLASS_VERSION  // HDF5 >= 1.13.2 identifies drivers by a number (256..511: testing)
  c.version = H5FD_CLASS_VERSION;
  c.value = static_cast<H5FD_class_value_t>(463);
#endif
  c.name = "hjzones_error_latching";
  c.maxaddr = (haddr_t{1} << (8 * sizeof(off_t) - 1)) - 1;
  c.fc_degree = H5F_CLOSE_STRONG;
  c.fapl_size = sizeof(DriverInfo);
  c.open = open_file;
  c.close = close_file;
  c.query = query;
  c.get_eoa = get_eoa;
  c.set_eoa = set_eoa;
  c.get_eof = get_eof;
  c.read = read;
  c.write = write;
  c.truncate = truncate;
  const H5FD_mem_t map[] = H5FD_FLMAP_DICHOTOMY;
  std::copy(std::begin(map), std::end(map), std::begin(c.fl_map));
  return c;
}

// The driver's ID, registered on first use (again if H5close unregistered it).
hid_t driver_id(const std::string& path) {
  static const H5FD_class_t cls = make_class();
  static hid_t id = -1;
  if (id < 0 || H5Iis_valid(id) <= 0)
    id = check(H5FDregister(&cls), path + ": H5FDregister failed");
  return id;
}

}  // namespace

Handle error_latching_fapl(WriteErrors& errors, const std::string& path) {
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), path + ": H5Pcreate failed"), H5Pclose);
  check_status(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG),
               path + ": H5Pset_fclose_degree failed");
  const DriverInfo info{&errors};
  check_status(H5Pset_driver(fapl.get(), driver_id(path), &info), path + ": H5Pset_driver failed");
  return fapl;
}

}  // namespace hjzones::h5
