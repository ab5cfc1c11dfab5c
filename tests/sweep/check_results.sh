#!/usr/bin/env bash
# A study that survives being stopped: the 4-case tiny sweep with a results folder copies each
# finished case's compact result there; a second sweep folder with the same results folder
# runs nothing and tabulates all four; a budget too short for a case does not start it and
# says so; a case finished meanwhile by another sweep is not run again; a finished case's
# checkpoint is removed, and its fields too with keep_fields = false; --until past the end
# of a day is refused; --check names the cases found in the results.
# usage: check_results.sh RUNOUT SOURCE_DIR OUT_DIR
set -euo pipefail
runout=$1 src=$2 out=$3
sweep="$src/tests/sweep/tiny.toml"
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
res="$out/results"

# a budget shorter than the submerged cases' plans: they do not start, the dry ones (each
# planned under a second) still do, and the sweep stops cleanly and says why
"$runout" sweep "$sweep" --out "$out/short" --results "$out/short_results" --budget 1 > "$out/short.log" 2>&1 || { cat "$out/short.log"; fail "--budget 1 exited $?"; }
! grep -q "enabled-true: running" "$out/short.log" || { cat "$out/short.log"; fail "--budget 1 started a submerged case"; }
# (the second dry case may not fit either when a loaded machine runs the first slower than its plan)
grep -q "enabled-false: running" "$out/short.log" || { cat "$out/short.log"; fail "--budget 1 started no dry case"; }
grep -qE "[23] case\(s\) not started: none fits in the time left" "$out/short.log" || { cat "$out/short.log"; fail "no word on the cases left"; }
grep -q "left for a later start" "$out/short.log" || fail "no word on going on later"

# the first start: every case runs and its compact result lands in the results folder
"$runout" sweep "$sweep" --out "$out/a" --results "$res" --jobs 1 > "$out/a.log" 2>&1 || { cat "$out/a.log"; fail "first start exited $?"; }
[ "$(grep -c ": running" "$out/a.log")" -eq 4 ] || fail "first start did not run 4 cases"
n=0
for d in "$res"/*/; do
  [ -f "$d/summary.json" ] && [ -f "$d/series.csv" ] && [ -f "$d/config.toml" ] && [ -f "$d/sweep_case.json" ] || fail "result $d incomplete"
  [ ! -e "$d/run.h5" ] && [ ! -e "$d/checkpoint.h5" ] || fail "result $d holds more than the compact files"
  n=$((n + 1))
done
[ $n -eq 4 ] || fail "$n results, not 4"
[ -f "$res/sweep.json" ] && [ -f "$res/sweep.csv" ] || fail "no tables in the results folder"
# a results folder is committed: its tables name the sweep's files relative to it
! grep -qF "$src" "$res/sweep.json" && ! grep -qE '"(base|sweep_file)": "/' "$res/sweep.json" || fail "sweep.json names absolute paths: $(grep -F "$src" "$res/sweep.json")"
[ "$(tail -n +2 "$res/sweep.csv" | cut -d, -f6 | sort -u)" = done ] || fail "results' sweep.csv: $(cut -d, -f6 "$res/sweep.csv")"
[ "$(du -sk "$res" | cut -f1)" -lt 4096 ] || fail "results take $(du -sk "$res" | cut -f1) kB"

# a finished case keeps its fields but never its checkpoint: one left in a finished case's
# folder goes at the next start, which runs nothing
a0=$(ls -d "$out/a"/*/ | head -1)
[ -f "$a0/run.h5" ] || fail "finished case $a0 lost its run.h5 (keep_fields is true by default)"
echo stale > "$a0/checkpoint.h5"
"$runout" sweep "$sweep" --out "$out/a" --results "$res" > "$out/a2.log" 2>&1 || { cat "$out/a2.log"; fail "second start on a exited $?"; }
! grep -q ": running" "$out/a2.log" || fail "second start on a ran a case"
[ ! -e "$a0/checkpoint.h5" ] && [ -f "$a0/run.h5" ] || { cat "$out/a2.log"; fail "the finished case's checkpoint was not removed, or its run.h5 was"; }
grep -q "finished; removed checkpoint.h5 (" "$out/a2.log" || { cat "$out/a2.log"; fail "no word on the checkpoint removed"; }

# keep_fields = false: a case that checkpointed as it ran keeps its compact result (in its
# folder and the results folder) and log, and neither its checkpoint nor its fields
cat > "$out/tidy.toml" <<TIDY
base = "$src/configs/tiny.toml"
name = "tidy"
results = "tidy_results"
keep_fields = false
[set]
"run.t_end" = 1.0
"fluid.settle_time" = 0.05
"run.checkpoint_clock" = "sim"
"run.checkpoint_every" = 0.25
[vary]
"fluid.enabled" = [true]
TIDY
"$runout" sweep "$out/tidy.toml" --out "$out/tidy" > "$out/tidy.log" 2>&1 || { cat "$out/tidy.log"; fail "keep_fields = false sweep exited $?"; }
t0="$out/tidy/enabled-true"
for f in summary.json series.csv config.toml sweep_case.json log.txt; do [ -f "$t0/$f" ] || fail "keep_fields = false removed $f"; done
for f in checkpoint.h5 run.h5 run.xdmf; do [ ! -e "$t0/$f" ] || fail "keep_fields = false left $f"; done
[ -f "$out/tidy_results/enabled-true/summary.json" ] || fail "keep_fields = false: no result copied"
# (the checkpoint named: the case wrote one as it ran, so the test tests its removal)
grep -q "finished; removed checkpoint.h5, run.h5, run.xdmf (" "$out/tidy.log" || { cat "$out/tidy.log"; fail "no word on the checkpoint and fields removed"; }

# another machine, a fresh sweep folder, the committed results: nothing runs
"$runout" sweep "$sweep" --check --out "$out/b" --results "$res" > "$out/check.log" 2>&1 || fail "--check failed"
[ "$(grep -c "(finished, in " "$out/check.log")" -eq 4 ] || { cat "$out/check.log"; fail "--check does not name the 4 results"; }
"$runout" sweep "$sweep" --out "$out/b" --results "$res" > "$out/b.log" 2>&1 || { cat "$out/b.log"; fail "second start exited $?"; }
! grep -q ": running" "$out/b.log" || fail "second start ran a case"
[ "$(grep -c "finished in $res" "$out/b.log")" -eq 4 ] || { cat "$out/b.log"; fail "second start did not take 4 cases from the results"; }
[ "$(tail -n +2 "$out/b/sweep.csv" | cut -d, -f6 | sort -u)" = done ] || fail "second sweep.csv: $(cut -d, -f6 "$out/b/sweep.csv")"

# a case another sweep finishes while this one runs is taken from the results, not run again:
# the four results appear once this sweep's first case is running
r2="$out/results2"
"$runout" sweep "$sweep" --out "$out/d" --results "$r2" --jobs 1 > "$out/d.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  grep -q ": running" "$out/d.log" 2>/dev/null && break
  sleep 0.1
done
mkdir -p "$r2"
for d in "$res"/*/; do cp -r "$d" "$r2/"; done
wait $pid || { cat "$out/d.log"; fail "the sweep beside another exited $?"; }
[ "$(grep -c ": running" "$out/d.log")" -eq 1 ] || { cat "$out/d.log"; fail "cases finished meanwhile were run again"; }
[ "$(grep -c "finished meanwhile, skipped" "$out/d.log")" -eq 3 ] || { cat "$out/d.log"; fail "no word on the cases finished meanwhile"; }

# the figures from the results folder alone
python=python3
"$python" -c "import matplotlib" 2> /dev/null || python=/usr/bin/python3
"$python" "$src/tools/plot_sweep.py" "$res" --out "$out/fig" > "$out/plot.log" 2>&1 || { cat "$out/plot.log"; fail "plot_sweep.py on the results failed"; }
[ -s "$out/fig/fig3_runout_time.png" ] || fail "no figure from the results"

# good and bad times (--check reads them too)
"$runout" sweep "$sweep" --check --out "$out/c" --until 23:59 > /dev/null 2>&1 || fail "--until 23:59 refused"
"$runout" sweep "$sweep" --check --out "$out/c" --until 2999-01-01T00:00 > /dev/null 2>&1 || fail "--until 2999-01-01T00:00 refused"
rc=0; "$runout" sweep "$sweep" --out "$out/c" --until 25:00 > "$out/until.log" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "until '25:00'.*allowed" "$out/until.log" || { cat "$out/until.log"; fail "--until 25:00: exit $rc"; }
rc=0; "$runout" sweep "$sweep" --out "$out/c" --until 2001-01-01T00:00 > "$out/until.log" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "it is past" "$out/until.log" || { cat "$out/until.log"; fail "--until in the past: exit $rc"; }
echo "sweep results: 4 cases copied, taken back by a fresh sweep folder, budget and --until honoured"
