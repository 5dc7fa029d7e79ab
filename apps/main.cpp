// hjzones command line: each command registers its flags and runner in its own file (flags.hpp);
// main() lists them, parses, runs the one given and reports errors and lost output.
#include <fcntl.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#ifdef HJZONES_WITH_MPI
#include "hjzones/mpi_comm.hpp"
#endif
#include "hjzones/slab.hpp"

#include "bench_command.hpp"
#include "flags.hpp"
#include "plot_command.hpp"
#include "scene_command.hpp"
#include "solve_command.hpp"
#include "verify_command.hpp"
#include "zone_commands.hpp"

namespace {

using namespace hjzones;

// A first argument that is neither a flag nor a subcommand, named (CLI11 would only say that
// a subcommand is required).
void check_subcommand(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return;
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == argv[1]) return;
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  throw std::invalid_argument(
      fmt::format("unknown subcommand '{}' (subcommands: {})", argv[1], names));
}

// A closed standard stream's descriptor would go to the next file opened, and printing would
// write into that file: each closed one is opened on /dev/null. Returns whether standard output
// was open.
bool open_standard_streams() {
  bool stdout_open = true;
  for (int fd = 0; fd <= 2; ++fd)
    if (fcntl(fd, F_GETFD) == -1 && errno == EBADF) {
      if (fd == 1) stdout_open = false;
      if (open("/dev/null", O_RDWR) < 0) break;  // takes fd, the lowest free descriptor
    }
  return stdout_open;
}

}  // namespace

int main(int argc, char** argv) {
  if (!open_standard_streams()) {
    fmt::print(stderr,
               "hjzones: error: standard output is closed; give it a file (>/dev/null to "
               "discard what hjzones prints)\n");
    return 2;
  }
  // Under an MPI launcher, the ranks of a distributed `compute`, `verify`, `falsify`,
  // `tightness` or `calibrate`; otherwise MPI is never started.
  std::unique_ptr<SlabComm> ranks;
#ifdef HJZONES_WITH_MPI
  std::unique_ptr<MpiSession> mpi;
  if (launched_by_mpi()) {
    mpi = std::make_unique<MpiSession>(argc, argv);
    ranks = mpi_world_comm();
  }
#endif
  const int rank = ranks ? ranks->rank() : 0;
  const bool several = ranks && ranks->ranks() > 1;
  CLI::App app{"hjzones: Hamilton-Jacobi reachability for perception safety zones"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hjzones " HJZONES_VERSION);
  // In the order `hjzones --help` lists them.
  const std::vector<cli::Command> commands = {cli::add_solve_command(app),
                                              cli::add_compute_command(app, ranks.get()),
                                              cli::add_volume_command(app),
                                              cli::add_query_command(app),
                                              cli::add_export_command(app),
                                              cli::add_scene_command(app),
                                              cli::add_frames_command(app),
                                              cli::add_filter_command(app),
                                              cli::add_demo_command(app),
                                              cli::add_solver_demo_command(app),
                                              cli::add_plot_command(app),
                                              cli::add_bench_command(app),
                                              cli::add_verify_command(app, ranks.get()),
                                              cli::add_calibrate_command(app, ranks.get()),
                                              cli::add_falsify_command(app, ranks.get()),
                                              cli::add_tightness_command(app, ranks.get())};

  try {
    check_subcommand(app, argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "hjzones: error: {}\n", e.what());
    return 2;
  }
  auto run = [&]() -> int {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {  // CLI11_PARSE, but the output checked below
      return app.exit(e);
    }
    for (const cli::Command& c : commands)
      if (c.app->parsed()) {
        // Every rank knows this alike: rank 0 says it, and they all end without MPI_Abort.
        const std::string name = c.app->get_name();
        if (several && name != "compute" && name != "verify" && name != "falsify" &&
            name != "tightness" && name != "calibrate")
          throw RanksRefused(fmt::format("hjzones {} runs as one process; of the commands only "
                                         "compute, verify, falsify, tightness and calibrate run "
                                         "on several ranks (mpirun -np K hjzones compute ...)",
                                         name),
                             rank == 0);
        return c.run();
      }
    throw std::logic_error("no command was parsed");
  };
  int rc = 0;
  try {
    rc = run();
  } catch (const RanksRefused& e) {  // on every rank at once: each that refused says why
    if (e.here() || rank == 0)
      fmt::print(stderr, "hjzones: error{}: {}\n", several ? fmt::format(" (rank {})", rank) : "",
                 e.what());
    rc = 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "hjzones: error{}: {}\n", several ? fmt::format(" (rank {})", rank) : "",
               e.what());
    rc = 2;
#ifdef HJZONES_WITH_MPI
    // The other ranks may be waiting for this one: end them all.
    if (several) {
      std::fflush(stderr);
      mpi_abort(rc);
    }
#endif
  }
  // What was printed must have reached standard output (a full disk, a closed pipe): a command
  // whose output was lost does not succeed.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    fmt::print(stderr, "hjzones: error: writing to standard output failed: {}\n",
               std::strerror(errno));
    return rc ? rc : 2;
  }
  return rc;
}
