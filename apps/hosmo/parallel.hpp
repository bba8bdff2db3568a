/// @file
/// The processes a verb runs as (docs/campaigns.md): the MPI world when the
/// program was launched by an MPI launcher (mpirun, mpiexec, srun) and built
/// with MPI, otherwise this process alone.  MPI is started on first use
/// only, so every other verb, and every run outside a launcher, never
/// touches it.
#pragma once

#include "hosmo/tune/communicator.hpp"

namespace hosmo::cli {

/// True when an MPI launcher started this process (its environment says so).
bool launched_by_mpi();

/// The world communicator: MPI's when launched_by_mpi() and hosmo was built
/// with MPI (MPI_Init_thread on the first call), else the local one.
Communicator& world();

/// True on every rank but 0 of a started MPI world (they stay silent).
bool secondary_rank();

/// MPI_Finalize, when world() started MPI (run_main calls it at the end).
void finalize_world();

/// "MPI (Open MPI …)" or "no MPI": what this build has.
const char* mpi_build_info();

}  // namespace hosmo::cli
