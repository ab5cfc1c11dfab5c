#!/usr/bin/env bash
# A damaged run says so: run.h5 cut to half, summary.json cut short, series.csv cut mid-row;
# analyze and render name the file, say "damaged" or "truncated", and exit 4.
#   check_damaged.sh RUNOUT TINY_TOML OUT
set -uo pipefail
runout=$1 tiny=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
fail=0
"$runout" run "$tiny" --out "$out/whole" --set fluid.enabled=false --set run.t_end=0.5 > "$out/run.log" 2>&1 ||
  { cat "$out/run.log"; echo "FAIL the run"; exit 1; }
"$runout" analyze "$out/whole" > /dev/null 2>&1 || { echo "FAIL analyze of the whole run"; fail=1; }
damage() {  # NAME FILE BYTES: a copy of the run with FILE cut to BYTES
  cp -r "$out/whole" "$out/$1"
  truncate -s "$3" "$out/$1/$2"
}
expect() {  # WHAT RC MESSAGE-PATTERN COMMAND...
  local what=$1 want=$2 pat=$3; shift 3
  msg=$("$@" 2>&1); rc=$?
  if [ $rc != "$want" ] || ! grep -q "$pat" <<< "$msg"; then echo "FAIL $what (exit $rc): $msg"; fail=1; fi
}
h5=$(stat -c %s "$out/whole/run.h5")
damage h5 run.h5 $((h5 / 2))
expect "analyze, run.h5 cut to half" 4 "run.h5.*damaged or truncated ($((h5 / 2)) bytes)" "$runout" analyze "$out/h5"
expect "analyze of run.h5 itself" 4 "damaged or truncated" "$runout" analyze "$out/h5/run.h5"
expect "render, run.h5 cut to half" 4 "run.h5.*damaged or truncated" "$runout" render "$out/h5" --out "$out/h5/fr"
damage h5zero run.h5 0
expect "render, run.h5 empty" 4 "damaged or truncated (0 bytes)" "$runout" render "$out/h5zero" --out "$out/h5zero/fr"
damage summary summary.json 200
expect "analyze, summary.json cut short" 4 "summary.json' is damaged or truncated" "$runout" analyze "$out/summary"
rows=$(wc -c < "$out/whole/series.csv")
damage series series.csv $((rows / 2))
expect "analyze, series.csv cut mid-row" 4 "series.csv' is truncated or damaged at line" "$runout" analyze "$out/series"
[ $fail = 0 ] && echo "damaged runs: analyze and render say so, exit 4"
exit $fail
