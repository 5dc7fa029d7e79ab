// The SlabComm of a distributed solve over MPI (built when CMake finds MPI: HJZONES_MPI, the
// target hjzones_mpi). MPI's own types stay in src/distributed/mpi_comm.cpp.
#pragma once

#include <memory>

#include "hjzones/slab.hpp"

namespace hjzones {

// MPI initialised for the program's lifetime (MPI_THREAD_FUNNELED: only the thread that made it
// calls MPI; OpenMP threads work between the calls) and finalised on destruction. Throws
// std::runtime_error if the library cannot give that thread level.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// The ranks of MPI_COMM_WORLD (an MpiSession must be alive).
std::unique_ptr<SlabComm> mpi_world_comm();

// Whether an MPI launcher (mpirun, mpiexec, srun) started this process: the environment
// variables each sets for its ranks. `hjzones` starts MPI only then; without a launcher it is one
// process and never calls MPI.
bool launched_by_mpi();

// Ends every rank of the job with exit status `code` (an error on one rank that the others
// cannot know of, which would leave them waiting).
[[noreturn]] void mpi_abort(int code);

}  // namespace hjzones
