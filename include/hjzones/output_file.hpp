// Checks on a file about to be written, made before a long computation so that it does not fail
// (or destroy something) only at the end. Every writer of hjzones writes to PATH.tmp and
// renames it onto PATH once complete, so PATH is the old file or the whole new one.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace hjzones {

// Throws std::invalid_argument "WHAT 'PATH': ..." when PATH is empty, is a directory or another
// non-regular file (a device, a socket; a rename would replace it), is one of the `inputs`
// (the same file, by identity, not by spelling), or lies in a directory that is missing, not
// a directory, or in which PATH.tmp cannot be created (tried, then removed; a stale PATH.tmp
// file is removed first).
void check_output_file(const std::string& path, std::string_view what,
                       const std::vector<std::string>& inputs = {});

// Removes PATH.tmp (a regular file or a link, never what a link points to) left behind by a
// writer that was killed while writing; returns whether there was one.
bool remove_stale_temporary(const std::string& path);

}  // namespace hjzones
