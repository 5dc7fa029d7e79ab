// HDF5 plumbing shared by the value-file writer and reader: owned handles, a session that
// serialises calls and silences HDF5's error printing, and error helpers. Internal to src/.
#pragma once

#include <hdf5.h>

#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "hjzones/value_file.hpp"

namespace hjzones::h5 {

inline constexpr const char* kFormat = "hjzones-value";
inline constexpr std::int64_t kFormatVersion = 1;
inline constexpr hsize_t kChunkBytes = hsize_t{1} << 20;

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
inline std::string hdf5_detail() {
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

[[noreturn]] inline void fail(const std::string& message) {
  const std::string detail = hdf5_detail();
  throw std::runtime_error(detail.empty() ? message : message + " (HDF5: " + detail + ")");
}

inline hid_t check(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return id;
}

inline void check_status(herr_t status, const std::string& what) {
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

inline const std::set<std::string>& reserved_set() {
  static const std::set<std::string> s(reserved_value_file_attributes().begin(),
                                       reserved_value_file_attributes().end());
  return s;
}

}  // namespace hjzones::h5
