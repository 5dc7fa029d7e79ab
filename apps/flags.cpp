#include "flags.hpp"

#include <exception>

#include <fmt/format.h>

#include "hjzones/arguments.hpp"
#include "hjzones/solver_options.hpp"

namespace hjzones::cli {
namespace {

// `accepts(text)` is false (or throws) for a value the option refuses; `must_be` says why.
template <class Accepts>
CLI::Validator strict_check(Accepts accepts, const std::string& must_be,
                            const std::string& description) {
  return CLI::Validator(
      [=](std::string& text) {
        try {
          if (accepts(text)) return std::string();
        } catch (const std::exception&) {
        }
        return fmt::format("'{}' must be {}", text, must_be);
      },
      description);
}

}  // namespace

CLI::Validator integer_check(const char* what, long long lo, long long hi) {
  return strict_check(
      [=](const std::string& t) {
        parse_integer(t, what, lo, hi);
        return true;
      },
      fmt::format("an integer in [{}, {}]", lo, hi), fmt::format("{}..{}", lo, hi));
}

CLI::Validator threads_check() {
  return strict_check(
      [](const std::string& t) {
        parse_integer(t, "--threads", 0, max_threads);
        return true;
      },
      fmt::format("an integer in [0, {}] (0: all cores)", max_threads),
      fmt::format("0..{}", max_threads));
}

CLI::Validator number_check(const char* what, double lo, bool open_lo) {
  const std::string bound = fmt::format("{} {}", open_lo ? ">" : ">=", lo);
  return strict_check(
      [=](const std::string& t) {
        const double v = parse_finite_number(t, what);
        return open_lo ? v > lo : v >= lo;
      },
      "a finite number " + bound, bound);
}

CLI::Validator finite_check(const char* what) {
  return strict_check(
      [=](const std::string& t) {
        parse_finite_number(t, what);
        return true;
      },
      "a finite number", "finite");
}

void add_demo_flags(CLI::App* app, DemoFlags& flags) {
  app->add_option("--out-dir", flags.out_dir, "folder for the files written");
  app->add_option("--threads", flags.threads, "OpenMP threads (0: all)")->check(threads_check());
  app->add_flag("--quiet", flags.quiet, "no progress bar");
}

}  // namespace hjzones::cli
