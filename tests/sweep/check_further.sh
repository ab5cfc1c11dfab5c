#!/usr/bin/env bash
# Further deposits (further_seeds): the first deposits of a column run first; the third runs
# exactly when their submerged minus dry is within twice their spread, which the sweep says;
# --check marks it; a further_seeds without setup.seed in [vary] is refused.
# usage: check_further.sh RUNOUT SOURCE_DIR OUT_DIR
set -euo pipefail
runout=$1 src=$2 out=$3
sweep="$src/tests/sweep/further.toml"
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$runout" sweep "$sweep" --check --out "$out/run" > "$out/check.log" 2>&1 || { cat "$out/check.log"; fail "--check"; }
[ "$(grep -c "seed-3: .*a further deposit" "$out/check.log")" -eq 2 ] || { cat "$out/check.log"; fail "--check does not mark the 2 further cases"; }
# first start: the four first deposits; the third not yet (decided once they are in)
"$runout" sweep "$sweep" --out "$out/run" > "$out/first.log" 2>&1 || { cat "$out/first.log"; fail "first start exited $?"; }
[ "$(grep -c ": running" "$out/first.log")" -eq 4 ] || { cat "$out/first.log"; fail "first start did not run the 4 first deposits"; }
! grep -q "seed-3: running" "$out/first.log" || fail "a further deposit ran before its column's first ones were in"
# second start: the rule decides, and the further deposits run or not as it says
"$runout" sweep "$sweep" --out "$out/run" > "$out/second.log" 2>&1 || { cat "$out/second.log"; fail "second start exited $?"; }
line=$(grep "the column of" "$out/second.log") || { cat "$out/second.log"; fail "no word on the column"; }
diff=$(sed -E 's/.*submerged minus dry ([-0-9.e]+) L_i, spread ([-0-9.e]+).*/\1/' <<< "$line")
spread=$(sed -E 's/.*submerged minus dry ([-0-9.e]+) L_i, spread ([-0-9.e]+).*/\2/' <<< "$line")
close=$(python3 -c "print(1 if abs($diff) < 2 * $spread else 0)")
ran=$(grep -c "seed-3: running" "$out/second.log" || true)
if [ "$close" = 1 ]; then
  [ "$ran" -eq 2 ] && grep -q "within twice the spread" <<< "$line" || fail "close ($line) but $ran further cases ran"
else
  [ "$ran" -eq 0 ] && grep -q "no further deposit needed" <<< "$line" || fail "not close ($line) but $ran further cases ran"
fi
# the values the sweep used are the cases' own
python3 - "$out/run" "$diff" "$spread" <<'PY' || fail "the sweep's difference or spread is not the cases'"
import json, os, sys
root, diff, spread = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
v = {}
for d in os.listdir(root):
    p = os.path.join(root, d, "summary.json")
    if os.path.exists(p) and "seed-3" not in d:
        v[d] = json.load(open(p))["final_runout_normalized"]
dry = [x for k, x in v.items() if "enabled-false" in k]
wet = [x for k, x in v.items() if "enabled-true" in k]
d = sum(wet) / len(wet) - sum(dry) / len(dry)
s = max(max(wet) - min(wet), max(dry) - min(dry))
ok = abs(d - diff) <= 1e-5 * max(1, abs(d)) + 1e-6 and abs(s - spread) <= 1e-5 * max(1, s) + 1e-6
print(f"further deposits: difference {d:.6g}, spread {s:.6g} (the sweep said {diff}, {spread})")
sys.exit(0 if ok and len(dry) == 2 and len(wet) == 2 else 1)
PY
# a further_seeds needs setup.seed in [vary]
printf 'base = "%s"\nfurther_seeds = [3]\n[vary]\n"fluid.enabled" = [false, true]\n' "$src/configs/tiny.toml" > "$out/bad.toml"
rc=0; "$runout" sweep "$out/bad.toml" --check > "$out/bad.log" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "further_seeds.*allowed: .*setup.seed" "$out/bad.log" || { cat "$out/bad.log"; fail "bad further_seeds: exit $rc"; }
echo "further deposits: run exactly where the rule says ($line)"
