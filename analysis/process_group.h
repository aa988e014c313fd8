// The processes of one study started by `mpirun -np N aeroblocks ...` (Open MPI from the
// Debian packages). map_points (point_map.h) shares the points of a study out among them and
// gathers every result on every process; only the first process (rank 0) prints the study's
// results and writes its summary files. Without mpirun there is one process.
//
// MPI lives in a module (libaeroblocks_mpi.so, runtime/core/module.h) opened only when the
// environment says a launcher started this process among several, so that no other run pays
// for loading and starting MPI.
#pragma once

#include <string>
#include <vector>

namespace aeroblocks::analysis {

struct ProcessGroup {
  int rank = 0;
  int size = 1;
  bool primary() const { return rank == 0; }
};

// The number of processes a launcher (mpirun: OMPI_COMM_WORLD_SIZE, or PMI_SIZE) says this
// process is one of; 1 when none did.
int launched_processes();

// This process's group. The first call starts MPI when launched_processes() > 1; it throws
// InputError when this build has no MPI module (configured without libopenmpi-dev). Call it
// from the main thread.
const ProcessGroup& process_group();

// Every process's `mine`, in rank order, on every process (one process: {mine}). Collective:
// every process of the group must call it, in the same order.
std::vector<std::string> gather_to_all(const std::string& mine);

}  // namespace aeroblocks::analysis
