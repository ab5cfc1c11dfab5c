#!/usr/bin/env bash
# A case longer than the time given runs in stretches (--checkpoint-at-limit): started though
# its plan does not fit, stopped at the limit with a checkpoint (status "stopped", not
# failed), planned to what is left, resumed first at the next start and finished there, its
# wall time summed over both stretches. Without a limit the flag is refused. A case that
# stopped at an instability is not run again as it is, until --retry-unstable.
# usage: check_stretches.sh RUNOUT SOURCE_DIR OUT_DIR
set -euo pipefail
runout=$1 src=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
cat > "$out/long.toml" <<EOF
base = "$src/configs/tiny.toml"
name = "long"
[set]
"run.t_end" = 4.0
"fluid.settle_time" = 0.05
[vary]
"fluid.enabled" = [false, true]
EOF
sw="$out/long.toml"
o="$out/o"
wet="$o/enabled-true"

rc=0; "$runout" sweep "$sw" --out "$o" --checkpoint-at-limit > "$out/nolimit.log" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "checkpoint-at-limit.*allowed: with --budget" "$out/nolimit.log" || { cat "$out/nolimit.log"; fail "no limit: exit $rc"; }

# the dry twin first (it deposits the column), so the submerged case spends its stretch running
"$runout" sweep "$sw" --out "$o" --case 0 > "$out/dry.log" 2>&1 || { cat "$out/dry.log"; fail "the dry case exited $?"; }
# 5 s: less than the submerged case's plan and its run (tens of seconds on 2 cores)
"$runout" sweep "$sw" --out "$o" --budget 5 --checkpoint-at-limit > "$out/a.log" 2>&1 || { cat "$out/a.log"; fail "first stretch exited $?"; }
grep -q "enabled-true: running" "$out/a.log" || { cat "$out/a.log"; fail "the case that does not fit was not started"; }
grep -q "enabled-true: stopped at the time limit at t = .* tau_c, checkpoint saved" "$out/a.log" || { cat "$out/a.log" "$wet/log.txt"; fail "not stopped at the limit with a checkpoint"; }
grep -q "1 case(s) left for a later start" "$out/a.log" || { cat "$out/a.log"; fail "no word on the case left"; }
[ -f "$wet/checkpoint.h5" ] && [ ! -e "$wet/summary.json" ] || fail "the stopped case has no checkpoint, or a summary"
grep -q '^1,enabled-true,true,.*,stopped,stopped at the time limit,143,' "$o/sweep.csv" || { cat "$o/sweep.csv"; fail "sweep.csv does not say stopped"; }
grep -q "0 failed" "$out/a.log" || { cat "$out/a.log"; fail "the stopped case counted as failed"; }
first=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$wet/sweep_case.json")

# what is left is planned from the checkpoint, and the stopped case goes first
"$runout" sweep "$sw" --out "$o" --check > "$out/check.log" 2>&1 || fail "--check failed"
grep -q "enabled-true: expected at most .*, what is left from its checkpoint near" "$out/check.log" || { cat "$out/check.log"; fail "--check does not plan what is left"; }
grep -q "runs next: 1 " "$out/check.log" || grep -q "runs next: 1 (" "$out/check.log" || { cat "$out/check.log"; fail "the stopped case does not go first"; }

# the next start resumes it and finishes it
"$runout" sweep "$sw" --out "$o" --budget 600 --checkpoint-at-limit > "$out/b.log" 2>&1 || { cat "$out/b.log"; fail "second stretch exited $?"; }
grep -q "enabled-true: resuming" "$out/b.log" || { cat "$out/b.log"; fail "not resumed"; }
grep -q "enabled-true: done" "$out/b.log" || { cat "$out/b.log"; fail "not finished"; }
[ -f "$wet/summary.json" ] && [ ! -e "$wet/checkpoint.h5" ] || fail "no summary, or the checkpoint left behind"
/usr/bin/python3 - "$wet/sweep_case.json" "$first" <<'PY' || fail "the wall time is not summed over the stretches"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["action"] == "resumed" and r["stretches"] == 2, r
assert r["wall_seconds"] > float(sys.argv[2]), (r["wall_seconds"], sys.argv[2])
PY
grep -q '^1,enabled-true,true,.*,done,resumed,0,' "$o/sweep.csv" || { cat "$o/sweep.csv"; fail "sweep.csv does not say done"; }

# a case whose last run stopped at an instability (exit 3) with the values it has now is left
# out (it would stop at the same step) until --retry-unstable; its status says unstable
dry="$o/enabled-false"
/usr/bin/python3 - "$dry/sweep_case.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); r["exit_code"] = 3; r["action"] = "ran"
json.dump(r, open(sys.argv[1], "w"))
PY
rm "$dry/summary.json"
"$runout" sweep "$sw" --out "$o" --check > "$out/check2.log" 2>&1 || fail "--check failed"
grep -q "enabled-false: .*(stopped at an instability; not run again as it is" "$out/check2.log" || { cat "$out/check2.log"; fail "--check does not mark the unstable case"; }
rc=0; "$runout" sweep "$sw" --out "$o" > "$out/c.log" 2>&1 || rc=$?
[ $rc -eq 1 ] || { cat "$out/c.log"; fail "a sweep with an unstable case left out exited $rc, not 1"; }
! grep -q "enabled-false: running" "$out/c.log" || { cat "$out/c.log"; fail "the unstable case was run again as it is"; }
grep -q "enabled-false: stopped at an instability with these values.*--retry-unstable" "$out/c.log" || { cat "$out/c.log"; fail "no word on the unstable case"; }
grep -q '^0,enabled-false,false,.*,unstable,ran,3,' "$o/sweep.csv" || { cat "$o/sweep.csv"; fail "sweep.csv does not say unstable"; }
"$runout" sweep "$sw" --out "$o" --retry-unstable > "$out/d.log" 2>&1 || { cat "$out/d.log"; fail "--retry-unstable exited $?"; }
grep -q "enabled-false: running" "$out/d.log" && [ -f "$dry/summary.json" ] || { cat "$out/d.log"; fail "--retry-unstable did not run it"; }
echo "sweep stretches: stopped at the limit with a checkpoint, planned to what was left, resumed and finished; an unstable case left out until --retry-unstable"
