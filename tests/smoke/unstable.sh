#!/usr/bin/env bash
# A run that stops at an instability keeps what it measured, and continues only on request:
#  1. configs/tiny.toml with water's viscosity at tau = 0.502 and no sub-grid model: the fluid
#     around the grains blows up (exit 3, at ~2.6 tau_c), series.csv and run.h5's /series up
#     to the last row, diagnostic.h5 with the last good state and the reason, no summary.json;
#  2. --resume: refused (exit 2), naming --from-diagnostic;
#  3. --resume --from-diagnostic, same config: the same stop again;
#  4. --resume --from-diagnostic with a key that shapes the deposit changed: refused (exit 2);
#  5. --resume --from-diagnostic with the sub-grid model switched on: goes past the stop and
#     finishes (run.t_end = 3).
set -euo pipefail
runout="$1" config="$2" work="$3" py="${4:-python3}"
export OMP_WAIT_POLICY=PASSIVE
sets=(--set fluid.tau=0.502 --set fluid.viscosity=1e-6 --set fluid.smagorinsky=0 --set run.t_end=3
      --set output.frame_every=1 --set "setup.cache_dir=\"$work/cache\"")
rm -rf "$work"
mkdir -p "$work"
run=$work/run

expect_rc() {  # want, command...
  local want=$1 rc=0
  shift
  "$@" > "$work/out.txt" 2>&1 || rc=$?
  [ "$rc" = "$want" ] || { cat "$work/out.txt"; echo "exit $rc, want $want: $*"; exit 1; }
}

expect_rc 3 "$runout" run "$config" --out "$run" "${sets[@]}"
grep -q "the fluid" "$work/out.txt" || { cat "$work/out.txt"; echo "no message about the fluid"; exit 1; }
first_stop=$(grep "error:" "$work/out.txt")
[ -f "$run/diagnostic.h5" ] && [ ! -f "$run/summary.json" ] || { ls "$run"; echo "want diagnostic.h5, no summary.json"; exit 1; }
"$py" - "$run" <<'PY'
import csv, sys
import h5py
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/series.csv")))
t = [float(r["t_over_tau_c"]) for r in rows]
assert len(rows) > 50 and t[-1] > 1.0, (len(rows), t[-1:])
with h5py.File(d + "/run.h5") as f:
    n = f["series/t_over_tau_c"].shape[0]
    assert n == len(rows), (n, len(rows))
with h5py.File(d + "/diagnostic.h5") as f:
    why = bytes(f["run/stopped_by"][()]).decode()
    assert "fluid" in why, why
    saved = f["observer/series"][()]
    cols = int(f["observer/columns"][()].item())
    t_good = saved[-cols + 1]
    assert t[-1] - 0.2 < t_good < t[-1], (t_good, t[-1])
print(f"stopped after {len(rows)} rows at {t[-1]:.3f} tau_c; last good state at {t_good:.3f} tau_c")
PY

expect_rc 2 "$runout" run "$config" --out "$run" "${sets[@]}" --resume
grep -q -- "--from-diagnostic" "$work/out.txt" || { cat "$work/out.txt"; echo "refusal does not name --from-diagnostic"; exit 1; }

expect_rc 3 "$runout" run "$config" --out "$run" "${sets[@]}" --resume --from-diagnostic
again=$(grep "error:" "$work/out.txt")
[ "$again" = "$first_stop" ] || { echo "another stop: '$again' vs '$first_stop'"; exit 1; }

expect_rc 2 "$runout" run "$config" --out "$run" "${sets[@]}" --set grains.stiffness=2e6 --resume --from-diagnostic
grep -q "shapes the deposit" "$work/out.txt" || { cat "$work/out.txt"; echo "deposit change not refused"; exit 1; }

expect_rc 0 "$runout" run "$config" --out "$run" "${sets[@]}" --set fluid.smagorinsky=0.15 --resume --from-diagnostic
[ -f "$run/summary.json" ] && [ ! -f "$run/diagnostic.h5" ] && [ -f "$run/config.before-diagnostic.toml" ] ||
  { ls "$run"; echo "the continued run left the wrong files"; exit 1; }
grep -q "smagorinsky = 0.15 " "$run/config.toml" || { echo "config.toml is not the continued run's"; exit 1; }
"$py" - "$run" <<'PY'
import json, sys
s = json.load(open(sys.argv[1] + "/summary.json"))
assert s["resumed"] is True and abs(s["t_end_tau_c"] - 3.0) < 0.02, (s["resumed"], s["t_end_tau_c"])
print("continued from the diagnostic state to", round(s["t_end_tau_c"], 3), "tau_c")
PY
echo "unstable: ok"
