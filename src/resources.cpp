#include "hjzones/resources.hpp"

#include <sys/resource.h>

namespace hjzones {

std::int64_t peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::int64_t(u.ru_maxrss) * 1024;  // Linux reports KiB
}

}  // namespace hjzones
