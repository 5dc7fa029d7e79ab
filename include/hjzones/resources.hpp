// Process and machine resource figures: reported next to solve summaries, and checked before
// a computation allocates its arrays.
#pragma once

#include <cstdint>
#include <string_view>

namespace hjzones {

// Peak resident set size of this process so far, in bytes (getrusage's ru_maxrss).
std::int64_t peak_resident_bytes();
// The machine's physical memory, in bytes (sysconf).
std::int64_t physical_memory_bytes();
// Memory the kernel can give without swapping now (/proc/meminfo's MemAvailable), in bytes;
// physical_memory_bytes() where that is unknown.
std::int64_t available_memory_bytes();

// Throws std::invalid_argument "WHAT needs about X GiB of memory, more than this machine's
// Y GiB" when `bytes` exceeds the physical memory (or is not a finite number).
void check_fits_in_memory(double bytes, std::string_view what);

}  // namespace hjzones
