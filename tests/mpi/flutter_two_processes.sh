#!/usr/bin/env bash
# Flutter by simulation with one process and with `mpirun -np 2`: the crossing it prints and
# every table it writes must be the same (points.csv without its wall-time column).
set -euo pipefail
mpirun=$1 aeroblocks=$2 source=$3 scratch=$4
rm -rf "$scratch" && mkdir -p "$scratch" && cd "$scratch"
args=(flutter "$source/diagrams/bact_open_loop.json" --method simulate --sweep V=100:116:4 --record 3 --threads 1)
"$aeroblocks" "${args[@]}" --out one > one.txt
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$mpirun" --oversubscribe -np 2 "$aeroblocks" "${args[@]}" --out two > two.txt
grep "flutter at" one.txt > one.lines || { echo "no crossing printed:"; cat one.txt; exit 1; }
grep "flutter at" two.txt > two.lines
diff one.lines two.lines || { echo "the crossings differ"; exit 1; }
[[ $(wc -l < two.lines) -eq $(wc -l < one.lines) ]]
strip() { python3 -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); i=r[0].index("seconds"); [print(",".join(c for j,c in enumerate(x) if j!=i)) for x in r]' "$1"; }
diff <(strip one/points.csv) <(strip two/points.csv) || { echo "points.csv differs"; exit 1; }
for f in one/*.csv; do
  [[ $(basename "$f") == points.csv ]] && continue
  cmp "$f" "two/$(basename "$f")" || { echo "$(basename "$f") differs"; exit 1; }
done
echo "flutter by simulation identical with 1 and 2 processes: $(cat one.lines)"
