#include "hjzones/zone_checkpoint.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "hjzones/value_file.hpp"

namespace hjzones {

void write_zone_checkpoint(const std::string& path, const ZoneCheckpoint& c,
                           const std::map<std::string, std::string>& identity) {
  ValueFileContents h;
  h.axes = c.axes;
  h.time = c.time;  // float64: the exact time-to-go a resume continues from
  h.attributes = identity;
  h.attributes["checkpoint_phase"] = c.phase;
  h.attributes["checkpoint_sweep_index"] = std::to_string(c.sweep_index);
  std::vector<std::pair<std::string, std::span<const float>>> arrays = {{"current", c.current}};
  if (!c.zone.empty()) arrays.emplace_back("zone", c.zone);
  write_value_file(path, h, arrays);
}

ZoneCheckpoint read_zone_checkpoint(const std::string& path,
                                    const std::map<std::string, std::string>& identity) {
  const ValueFileContents h = read_value_file_header(path);
  auto attribute = [&](const std::string& key) -> const std::string& {
    const auto it = h.attributes.find(key);
    if (it == h.attributes.end())
      throw std::runtime_error(
          fmt::format("{}: not a zone checkpoint (no attribute '{}')", path, key));
    return it->second;
  };
  for (const auto& [key, value] : identity)
    if (attribute(key) != value)
      throw std::runtime_error(fmt::format(
          "{}: the checkpoint was written for a different '{}'; delete it or run without --resume",
          path, key));
  ZoneCheckpoint c;
  c.phase = attribute("checkpoint_phase");
  c.sweep_index = std::stoi(attribute("checkpoint_sweep_index"));
  c.time = h.time;
  c.axes = h.axes;
  c.current = read_value_dataset(path, "current");
  if (std::find(h.datasets.begin(), h.datasets.end(), "zone") != h.datasets.end())
    c.zone = read_value_dataset(path, "zone");
  return c;
}

}  // namespace hjzones
