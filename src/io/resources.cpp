#include "hjzones/resources.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace hjzones {

std::int64_t peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::int64_t(u.ru_maxrss) * 1024;  // Linux reports KiB
}

std::int64_t physical_memory_bytes() {
  return std::int64_t(sysconf(_SC_PHYS_PAGES)) * std::int64_t(sysconf(_SC_PAGESIZE));
}

std::int64_t available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::int64_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  return physical_memory_bytes();
}

void check_fits_in_memory(double bytes, std::string_view what) {
  const double memory = double(physical_memory_bytes());
  constexpr double gib = 1024.0 * 1024 * 1024;
  if (!(bytes <= memory))
    throw std::invalid_argument(
        fmt::format("{} needs about {:.3g} GiB of memory, more than this machine's {:.1f} GiB",
                    what, bytes / gib, memory / gib));
}

}  // namespace hjzones
