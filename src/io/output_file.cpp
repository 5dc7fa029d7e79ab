#include "hjzones/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace hjzones {

namespace fs = std::filesystem;

void check_distinct_outputs(const std::vector<std::pair<std::string, std::string>>& outputs) {
  std::error_code ec;
  auto same = [&](const std::string& a, const std::string& b) {
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(fs::absolute(a, ec), ec) ==
           fs::weakly_canonical(fs::absolute(b, ec), ec);
  };
  for (std::size_t i = 0; i < outputs.size(); ++i)
    for (std::size_t j = i + 1; j < outputs.size(); ++j) {
      const auto& [what_a, a] = outputs[i];
      const auto& [what_b, b] = outputs[j];
      if (!a.empty() && !b.empty() && same(a, b))
        throw std::invalid_argument(
            fmt::format("{} '{}' and {} '{}' name the same file; give each output its own", what_a,
                        a, what_b, b));
    }
}

void check_output_file(const std::string& path, std::string_view what,
                       const std::vector<std::string>& inputs) {
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument(fmt::format("{} '{}': {}", what, path, why));
  };
  if (path.empty()) throw std::invalid_argument(fmt::format("{}: the path is empty", what));
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) fail("is a directory; give a file name");
  if (fs::exists(st)) {
    if (!fs::is_regular_file(st))
      fail("exists and is not a regular file (a device, pipe or socket); it would be replaced");
    for (const std::string& in : inputs)
      if (fs::equivalent(path, in, ec))
        fail(fmt::format("is the input file '{}'; writing would destroy it", in));
  }
  const fs::path parent = fs::path(path).parent_path();
  const fs::path dir = parent.empty() ? fs::path(".") : parent;
  const fs::file_status ds = fs::status(dir, ec);
  if (!fs::exists(ds)) fail(fmt::format("its directory '{}' does not exist", dir.string()));
  if (!fs::is_directory(ds)) fail(fmt::format("'{}' is not a directory", dir.string()));
  // The writer creates PATH.tmp in the same directory and renames it: try that now (root
  // passes permission checks, so only creating the file tells).
  const std::string tmp = path + ".tmp";
  remove_stale_temporary(path);
  if (fs::exists(fs::symlink_status(tmp, ec)))
    fail(fmt::format("its temporary file '{}' exists and is not a regular file", tmp));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0)
    fail(fmt::format("cannot create a file in its directory '{}': {}", dir.string(),
                     std::strerror(errno)));
  ::close(fd);
  ::unlink(tmp.c_str());
}

bool remove_stale_temporary(const std::string& path) {
  std::error_code ec;
  const std::string tmp = path + ".tmp";
  const fs::file_status st = fs::symlink_status(tmp, ec);
  if (!fs::is_regular_file(st) && !fs::is_symlink(st)) return false;
  return fs::remove(tmp, ec);
}

}  // namespace hjzones
