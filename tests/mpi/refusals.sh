#!/usr/bin/env bash
# What a user hears when mpirun cannot be used: a build without the MPI module, and a command
# that is one computation. Each is bad input (exit 2) with the reason; the environment a
# launcher sets is imitated, so no MPI is needed here.
set -uo pipefail
aeroblocks=$1 source=$2 scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
expect() {  # expect CODE TEXT -- command...
  local code=$1 text=$2; shift 3
  local out; out=$("$@" 2>&1); local got=$?
  [[ $got -eq $code ]] || { echo "exit $got (expected $code): $*"; echo "$out"; exit 1; }
  [[ $out == *"$text"* ]] || { echo "expected '$text' in: $out"; exit 1; }
}
diagram=$source/diagrams/bact_open_loop.json
expect 2 "no MPI module" -- env OMPI_COMM_WORLD_SIZE=2 AEROBLOCKS_MODULE_DIR=$scratch/none \
  "$aeroblocks" sweep "$diagram" --set V_factor=1,1.05 --stop 0.1 --no-plot --out s
expect 2 "not shared among processes" -- env OMPI_COMM_WORLD_SIZE=2 "$aeroblocks" run "$diagram" --stop 0.1
# One process: the launcher's variables say 1, nothing changes.
expect 0 "wrote 2 CSV files" -- env OMPI_COMM_WORLD_SIZE=1 \
  "$aeroblocks" sweep "$diagram" --set V_factor=1,1.05 --stop 0.1 --no-plot --out s1
echo "refusals as expected"
