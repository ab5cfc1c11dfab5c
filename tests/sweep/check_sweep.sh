#!/usr/bin/env bash
# The 4-case tiny sweep under `mpirun -n 2`: each case runs once, sweep.csv is complete, a
# second start skips every case; --emit-slurm writes a job array; --case K of a finished case
# skips it; the plot script makes its figures and report.md.
# usage: check_sweep.sh RUNOUT SOURCE_DIR OUT_DIR
set -euo pipefail
runout=$1 src=$2 out=$3
sweep="$src/tests/sweep/tiny.toml"
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }

# mpirun as root needs its consent (unless the environment gives it already)
mpi=(mpirun -n 2 --oversubscribe)
if [ "$(id -u)" -eq 0 ] && [ -z "${OMPI_ALLOW_RUN_AS_ROOT:-}" ]; then mpi+=(--allow-run-as-root); fi

# first start: every case runs, each exactly once
"${mpi[@]}" "$runout" sweep "$sweep" --out "$out/run" --jobs 1 > "$out/first.log" 2>&1 || { cat "$out/first.log"; fail "first start exited $?"; }
csv="$out/run/sweep.csv"
[ -f "$csv" ] || fail "no sweep.csv"
[ -f "$out/run/sweep.json" ] || fail "no sweep.json"
[ "$(tail -n +2 "$csv" | wc -l)" -eq 4 ] || fail "sweep.csv has $(tail -n +2 "$csv" | wc -l) rows, not 4"
for k in 0 1 2 3; do
  n=$(grep -c "sweep: case $k .*: running" "$out/first.log" || true)
  [ "$n" -eq 1 ] || fail "case $k started $n times"
done
head -1 "$csv" | grep -q "^index,case,bed.slope_deg,fluid.enabled,volume_m2,status,action,exit_code,wall_seconds,final_runout_normalized" ||
  fail "sweep.csv header: $(head -1 "$csv")"
while IFS=, read -r idx name slope fluid vol status action code wall final _; do
  [ "$status" = done ] && [ "$action" = ran ] && [ "$code" = 0 ] || fail "row $idx: $status $action $code"
  [ -n "$final" ] && [ -n "$wall" ] || fail "row $idx: no runout or wall time"
  [ -f "$out/run/$name/summary.json" ] && [ -f "$out/run/$name/log.txt" ] || fail "case folder $name incomplete"
done < <(tail -n +2 "$csv")
# both ranks took cases
grep -q '"rank": 0' "$out"/run/*/sweep_case.json && grep -q '"rank": 1' "$out"/run/*/sweep_case.json || fail "one rank ran everything"

# second start: nothing runs, every case is skipped, summaries untouched
stamp=$(stat -c %Y "$out"/run/*/summary.json | sort | tr '\n' ' ')
"${mpi[@]}" "$runout" sweep "$sweep" --out "$out/run" > "$out/second.log" 2>&1 || { cat "$out/second.log"; fail "second start failed"; }
! grep -q ": running" "$out/second.log" || fail "second start ran a case"
[ "$(grep -c 'finished, skipped' "$out/second.log")" -eq 4 ] || fail "second start did not skip 4 cases"
[ "$(tail -n +2 "$csv" | cut -d, -f6,7 | sort -u)" = "done,skipped" ] || fail "second sweep.csv: $(cut -d, -f6,7 "$csv")"
[ "$(stat -c %Y "$out"/run/*/summary.json | sort | tr '\n' ' ')" = "$stamp" ] || fail "summaries rewritten"

# --emit-slurm: a job array over the 4 cases, nothing run
"$runout" sweep "$sweep" --out "$out/run" --emit-slurm "$out/job.sbatch" > /dev/null
grep -q '^#SBATCH --array=0-3$' "$out/job.sbatch" || fail "no --array=0-3 in the SLURM script"
grep -q -- '--case "$SLURM_ARRAY_TASK_ID"' "$out/job.sbatch" || fail "no --case \$SLURM_ARRAY_TASK_ID"
grep -q '^#!/bin/bash' "$out/job.sbatch" && bash -n "$out/job.sbatch" || fail "SLURM script is not valid bash"
# what one array task does, on a finished case: skip it
"$runout" sweep "$sweep" --out "$out/run" --case 2 > "$out/task.log" 2>&1 || fail "--case 2 failed"
grep -q "case 2 .*finished, skipped" "$out/task.log" || fail "--case 2 did not skip the finished case"
rc=0; "$runout" sweep "$sweep" --out "$out/run" --case 4 > /dev/null 2>&1 || rc=$?
[ $rc -eq 2 ] || fail "--case 4 of 4 cases: exit $rc, not 2"

# figures and report
python=python3
"$python" -c "import matplotlib" 2> /dev/null || python=/usr/bin/python3
"$python" "$src/tools/plot_sweep.py" "$out/run" > "$out/plot.log" 2>&1 || { cat "$out/plot.log"; fail "plot_sweep.py failed"; }
for f in fig3_runout_time fig4_final_runout fig5_difference; do
  [ -s "$out/run/$f.png" ] || fail "no $f.png"
  [ "$(head -c 4 "$out/run/$f.png" | tail -c 3)" = PNG ] || fail "$f.png is not a PNG"
done
[ -s "$out/run/report.md" ] && grep -q "findings" "$out/run/report.md" || fail "no report.md"
echo "sweep: 4 cases once under mpirun -n 2, second start skipped them, SLURM script and figures ok"
