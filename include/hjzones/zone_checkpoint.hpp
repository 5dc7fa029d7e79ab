// Zone checkpoints on disk: a value file (written atomically) holding the current solve's
// values, the zone so far, the phase and the time reached, plus identity attributes (the
// scenario text, the method, ...) that a resume must match.
#pragma once

#include <map>
#include <string>

#include "hjzones/zones.hpp"

namespace hjzones {

void write_zone_checkpoint(const std::string& path, const ZoneCheckpoint& c,
                           const std::map<std::string, std::string>& identity);
// Throws std::runtime_error naming the file and the first identity attribute that differs.
ZoneCheckpoint read_zone_checkpoint(const std::string& path,
                                    const std::map<std::string, std::string>& identity);

}  // namespace hjzones
