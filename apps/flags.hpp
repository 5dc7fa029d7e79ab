// What every command's file shares: the registration contract and the flag checks.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace hjzones::cli {

// A command: its subcommand of the `hjzones` app, with its flags, and what runs once the
// command line has been parsed into them (returns the exit code). Each command's file has one
// `Command add_NAME_command(CLI::App& app)`; main() lists them.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// CLI11's own range checks print DBL_MAX in full; these name the bound in words, through the
// library's strict parsers (arguments.hpp). CLI11 names the option in front of their messages.
CLI::Validator integer_check(const char* what, long long lo, long long hi);
CLI::Validator threads_check();  // 0..max_threads, 0: all cores
CLI::Validator number_check(const char* what, double lo, bool open_lo);
CLI::Validator finite_check(const char* what);

// The flags of `demo` and `solver-demo`.
struct DemoFlags {
  std::string out_dir = "out";
  int threads = 0;
  bool quiet = false;
};
void add_demo_flags(CLI::App* app, DemoFlags& flags);

}  // namespace hjzones::cli
