#!/usr/bin/env bash
# The multi-objective design (NSGA-II) with one process and with `mpirun -np 2`, which share
# each generation's evaluations: the same Pareto front, byte for byte.
set -euo pipefail
mpirun=$1 aeroblocks=$2 source=$3 scratch=$4
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
args=(design "$source/diagrams/bact_analog_pi.json" --target "$source/diagrams/targets/bact_pareto_analog.json"
      --seed 3 --generations 3 --population 8 --threads 1)
"$aeroblocks" "${args[@]}" --out one > one.txt
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$mpirun" --oversubscribe -np 2 "$aeroblocks" "${args[@]}" --out two > two.txt
[[ -s one/front.csv ]] || { echo "no front written:"; cat one.txt; exit 1; }
[[ $(wc -l < one/front.csv) -ge 2 ]] || { echo "an empty front"; exit 1; }
cmp one/front.csv two/front.csv || { echo "the fronts differ"; diff one/front.csv two/front.csv | head; exit 1; }
echo "the same front of $(($(wc -l < one/front.csv) - 1)) points with 1 and 2 processes"
