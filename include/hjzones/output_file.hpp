// Checks on a file about to be written, made before a long computation so that it does not fail
// (or destroy something) only at the end. Every writer of hjzones writes to PATH.tmp and
// renames it onto PATH once complete, so PATH is the old file or the whole new one.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hjzones {

// Throws std::invalid_argument "WHAT 'PATH': ..." when PATH is empty, is a directory or another
// non-regular file (a device, a socket; a rename would replace it), is one of the `inputs`
// (the same file, by identity, not by spelling), or lies in a directory that is missing, not
// a directory, or in which PATH.tmp cannot be created (tried, then removed; a stale PATH.tmp
// file is removed first).
void check_output_file(const std::string& path, std::string_view what,
                       const std::vector<std::string>& inputs = {});

// Throws std::invalid_argument "WHAT1 'P1' and WHAT2 'P2' name the same file" when two of the
// (WHAT, PATH) `outputs` of one run would be written to one file (by identity when both exist,
// else by absolute, normalised path, a symbolic link followed); empty paths are skipped.
void check_distinct_outputs(const std::vector<std::pair<std::string, std::string>>& outputs);

// Removes PATH.tmp (a regular file or a link, never what a link points to) left behind by a
// writer that was killed while writing; returns whether there was one.
bool remove_stale_temporary(const std::string& path);

}  // namespace hjzones
