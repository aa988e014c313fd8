#!/usr/bin/env bash
# The same sweep with one process and with `mpirun -np 2`: every point's CSV byte for byte,
# and the summary table except its wall-time column, must be identical; each process must
# have run its share (the run says "in each of 2 processes").
set -euo pipefail
mpirun=$1 aeroblocks=$2 source=$3 scratch=$4
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
diagram=$source/diagrams/bact_open_loop.json
args=(sweep "$diagram" --set V_factor=0.9:1.1:0.05 --stop 0.5 --no-plot)
"$aeroblocks" "${args[@]}" --jobs 1 --out one > one.txt
# Root (CI) must say so to Open MPI; two processes on a 2-core machine need no more slots.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$mpirun" --oversubscribe -np 2 "$aeroblocks" "${args[@]}" --jobs 1 --out two > two.txt
grep -q "in each of 2 processes" two.txt || { echo "the two-process run did not run on 2 processes:"; cat two.txt; exit 1; }
n=0
for f in one/*.csv; do
  [[ $(basename "$f") == summary.csv ]] && continue
  cmp "$f" "two/$(basename "$f")" || { echo "point $(basename "$f") differs"; exit 1; }
  n=$((n + 1))
done
[[ $n -eq 5 ]] || { echo "expected 5 point files, found $n"; exit 1; }
# The summary without its "seconds" column (wall time).
strip() { python3 -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); i=r[0].index("seconds"); [print(",".join(c for j,c in enumerate(x) if j!=i)) for x in r]' "$1"; }
diff <(strip one/summary.csv) <(strip two/summary.csv) || { echo "the summaries differ"; exit 1; }
echo "5 points identical with 1 and 2 processes"
