// Process resource figures reported next to solve summaries.
#pragma once

#include <cstdint>

namespace hjzones {

// Peak resident set size of this process so far, in bytes (getrusage's ru_maxrss).
std::int64_t peak_resident_bytes();

}  // namespace hjzones
