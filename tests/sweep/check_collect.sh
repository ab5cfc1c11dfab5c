#!/usr/bin/env bash
# --collect on constructed case folders (no simulation): threshold volumes in sweep.csv and
# sweep.json against known answers, and all seven figures when every metric is present.
# usage: check_collect.sh RUNOUT SOURCE_DIR OUT_DIR
set -euo pipefail
runout=$1 src=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
cat > "$out/sweep.toml" <<EOF2
base = "$src/configs/tiny.toml"
[set]
"column.aspect_ratio" = 0.2
[vary]
"column.area" = [0.002, 0.004, 0.008]
"bed.slope_deg" = [0.0, 5.0]
"fluid.enabled" = [false, true]
EOF2
"$runout" sweep "$out/sweep.toml" --out "$out/s" --check > "$out/check.log"
# submerged minus dry: slope 0: -0.2, -0.1, +0.1 (threshold 0.006 m^2); slope 5: -0.1, +0.1,
# +0.2 (threshold 0.003 m^2)
python3 - "$out/s" <<'EOF2'
import json, math, os, sys
out = sys.argv[1]
diff = {0.0: [-0.2, -0.1, 0.1], 5.0: [-0.1, 0.1, 0.2]}
for i, a in enumerate([0.002, 0.004, 0.008]):
    for s in (0.0, 5.0):
        for wet in (False, True):
            d = os.path.join(out, f"area-{a:g}_slope_deg-{s:g}_enabled-{'true' if wet else 'false'}")
            os.makedirs(d, exist_ok=True)
            dry = 1.0 + 10 * a + 0.02 * s
            r = dry + (diff[s][i] if wet else 0.0)
            m = {"final_runout_normalized": r, "wall_seconds": 1.5, "t_end_tau_c": 10.0, "slope_deg": s, "fluid": wet,
                 "front_effective_stress_4tc": 100 * a * (0.5 if wet else 1.0),
                 "front_lift_peak": 0.3 if wet else 0.02, "lift_off_duration_tc": 0.5 if wet else 0.0}
            if wet:
                m.update({"excess_pore_pressure_shear_plane_1tc": -0.1 - a, "froude_peak": 0.5,
                          "hydroplaning_duration_tc": 3.0, "hydro_force_peak_normalized": 0.1 + a,
                          "free_surface_normalized": 50 - 1000 * a})
            else:
                m.update({"excess_pore_pressure_shear_plane_1tc": None, "froude_peak": None})
            json.dump(m, open(os.path.join(d, "summary.json"), "w"))
            with open(os.path.join(d, "series.csv"), "w") as f:
                f.write("t,t_over_tau_c,runout,runout_normalized,kinetic_energy" + (",froude,froude_printed" if wet else "") + "\n")
                for k in range(21):
                    t = k * 0.5
                    row = [t * 0.05, t, 0.0, r * (1 - math.exp(-t / (3 if wet else 2))), 0.0]
                    if wet:
                        row += [0.6 * t * math.exp(-t / 3), 0.5 * t * math.exp(-t / 3)]
                    f.write(",".join(f"{x:g}" for x in row) + "\n")
EOF2
"$runout" sweep "$out/sweep.toml" --out "$out/s" --collect > "$out/collect.log" || fail "--collect: $(cat "$out/collect.log")"
python3 - "$out/s" <<'EOF2'
import csv, json, sys
out = sys.argv[1]
j = json.load(open(f"{out}/sweep.json"))
t = {x["slope_deg"]: x["threshold_volume_m2"] for x in j["thresholds"]}
assert abs(t[0.0] - 0.006) < 1e-12 and abs(t[5.0] - 0.003) < 1e-12, t
rows = list(csv.DictReader(open(f"{out}/sweep.csv")))
assert len(rows) == 12, len(rows)
for r in rows:
    assert r["status"] == "done", r
    want = 0.006 if r["bed.slope_deg"] == "0" else 0.003
    assert abs(float(r["threshold_volume_m2"]) - want) < 1e-12, r
    if r["fluid.enabled"] == "false":
        assert r["excess_pore_pressure_shear_plane_1tc"] == "" and r["froude_peak"] == "", r
    # the head's lift-off, dry and submerged alike (constructed: 0.02 / 0.3 d, 0 / 0.5 tau_c)
    wet = r["fluid.enabled"] == "true"
    assert abs(float(r["front_lift_peak"]) - (0.3 if wet else 0.02)) < 1e-12, r
    assert abs(float(r["lift_off_duration_tc"]) - (0.5 if wet else 0.0)) < 1e-12, r
print("thresholds", t)
EOF2
python=python3
"$python" -c "import matplotlib" 2> /dev/null || python=/usr/bin/python3
"$python" "$src/tools/plot_sweep.py" "$out/s" > "$out/plot.log" 2>&1 || { cat "$out/plot.log"; fail "plot_sweep.py failed"; }
for f in fig3_runout_time fig4_final_runout fig5_difference fig6_pore_pressure fig7_front_stress fig8_froude fig9_hydro_force; do
  [ -s "$out/s/$f.png" ] || { cat "$out/plot.log"; fail "no $f.png"; }
done
grep -q "threshold volume above which submerged runs further, falling as the slope grows: \*\*holds" "$out/s/report.md" ||
  fail "report.md: $(grep -i threshold "$out/s/report.md")"
echo "collect: threshold volumes 0.006 and 0.003 m^2 as constructed; 7 figures and report.md"
