// Zone checkpoints on disk: a value file (written atomically) holding the current solve's
// values, the zone so far, the phase and the time reached, plus identity attributes (the
// scenario text, the method, ...) that a resume must match.
#pragma once

#include <map>
#include <string>

#include "hjzones/zones.hpp"

namespace hjzones {

// Also stores `checkpoint_checksum`, a CRC-32 over the identity, phase, sweep index, the bits of
// the time and the axes (docs/file-format.md); the arrays carry HDF5's Fletcher32 checksum.
// Throws std::invalid_argument for an identity key the checkpoint uses itself (checkpoint_phase,
// checkpoint_sweep_index, checkpoint_checksum) or a negative sweep index.
void write_zone_checkpoint(const std::string& path, const ZoneCheckpoint& c,
                           const std::map<std::string, std::string>& identity);
// Throws std::runtime_error naming the file and the problem: a malformed sweep index, a missing
// or mismatching checksum (the file was edited or damaged), the first identity attribute that
// differs, or a damaged array.
ZoneCheckpoint read_zone_checkpoint(const std::string& path,
                                    const std::map<std::string, std::string>& identity);

}  // namespace hjzones
