#include "hjzones/zone_checkpoint.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdint>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/value_file.hpp"

namespace hjzones {

namespace {

constexpr const char* kPhase = "checkpoint_phase";
constexpr const char* kSweepIndex = "checkpoint_sweep_index";
constexpr const char* kChecksum = "checkpoint_checksum";

std::string field(const std::string& s) {
  return fmt::format("{}:{}", s.size(), s);
}

std::string bits(double x) {
  return fmt::format("{:016x}", std::bit_cast<std::uint64_t>(x));
}

// The CRC-32 (zlib) of the canonical serialisation of everything a resume depends on besides the
// arrays, as 8 hex digits; docs/file-format.md describes it so that other tools can recompute it.
std::string checksum(const ValueFileContents& h) {
  std::string text = "hjzones-checkpoint-checksum 1\n";
  for (const auto& [name, value] : h.attributes)  // a std::map: in byte order of the names
    if (name != kChecksum) text += fmt::format("attribute {} {}\n", field(name), field(value));
  text += fmt::format("time {}\n", bits(h.time));
  for (const Axis& a : h.axes)
    text += fmt::format("axis {} {} {} {} {}\n", field(a.name), a.points, bits(a.lower),
                        bits(a.upper), a.periodic ? 1 : 0);
  uLong crc = crc32_z(0L, Z_NULL, 0);
  crc = crc32_z(crc, reinterpret_cast<const Bytef*>(text.data()), text.size());
  return fmt::format("{:08x}", crc);
}

}  // namespace

void write_zone_checkpoint(const std::string& path, const ZoneCheckpoint& c,
                           const std::map<std::string, std::string>& identity) {
  for (const char* key : {kPhase, kSweepIndex, kChecksum})
    if (identity.count(key) != 0)
      throw std::invalid_argument(fmt::format(
          "{}: identity attribute '{}' is reserved for the checkpoint itself", path, key));
  if (c.sweep_index < 0)
    throw std::invalid_argument(
        fmt::format("{}: sweep index {} must be >= 0", path, c.sweep_index));
  ValueFileContents h;
  h.axes = c.axes;
  h.time = c.time;  // float64: the exact time-to-go a resume continues from
  h.attributes = identity;
  h.attributes[kPhase] = c.phase;
  h.attributes[kSweepIndex] = std::to_string(c.sweep_index);
  h.attributes[kChecksum] = checksum(h);
  std::vector<std::pair<std::string, std::span<const float>>> arrays = {{"current", c.current}};
  if (!c.zone.empty()) arrays.emplace_back("zone", c.zone);
  write_value_file(path, h, arrays);
}

ZoneCheckpoint read_zone_checkpoint(const std::string& path,
                                    const std::map<std::string, std::string>& identity) {
  const ValueFileContents h = read_value_file_header(path);
  const std::string advice = "delete it or run without --resume";
  auto attribute = [&](const std::string& key) -> const std::string& {
    const auto it = h.attributes.find(key);
    if (it == h.attributes.end())
      throw std::runtime_error(
          fmt::format("{}: not a zone checkpoint (no attribute '{}')", path, key));
    return it->second;
  };
  ZoneCheckpoint c;
  c.phase = attribute(kPhase);
  const std::string& index = attribute(kSweepIndex);
  const char* end = index.data() + index.size();
  const auto [stop, error] = std::from_chars(index.data(), end, c.sweep_index);
  if (index.empty() || error != std::errc{} || stop != end || c.sweep_index < 0)
    throw std::runtime_error(
        fmt::format("{}: attribute '{}' is '{}', expected an integer >= 0 that fits an int; {}",
                    path, kSweepIndex, index, advice));
  const auto stored = h.attributes.find(kChecksum);
  if (stored == h.attributes.end())
    throw std::runtime_error(
        fmt::format("{}: attribute '{}' is missing (a checkpoint of an older hjzones?); {}", path,
                    kChecksum, advice));
  if (stored->second != checksum(h))
    throw std::runtime_error(fmt::format(
        "{}: checkpoint checksum mismatch: the file was modified or damaged; {}", path, advice));
  for (const auto& [key, value] : identity)
    if (attribute(key) != value)
      throw std::runtime_error(fmt::format(
          "{}: the checkpoint was written for a different '{}'; delete it or run without --resume",
          path, key));
  c.time = h.time;
  c.axes = h.axes;
  c.current = read_value_dataset(path, "current");
  if (std::find(h.datasets.begin(), h.datasets.end(), "zone") != h.datasets.end())
    c.zone = read_value_dataset(path, "zone");
  return c;
}

}  // namespace hjzones
