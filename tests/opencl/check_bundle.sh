#!/usr/bin/env bash
# The device check as a bare machine runs it: the bundle (gpu_check, its libraries, the C
# library and its loader) made here, then scripts/gpu-check with an empty environment (env -i:
# no LD_LIBRARY_PATH, nothing but PATH) runs it through the bundled loader, writes one JSON
# line a part and the whole object last, within --budget.
#   check_bundle.sh SOURCE_DIR BUILD_DIR OUT PYTHON
set -euo pipefail
src=$1 build=$2 out=$3 py=$4
rm -rf "$out"
mkdir -p "$out"
"$src/scripts/gpu-check" --build "$build" --bundle --quick > "$out/bundle.log"
ls "$build"/gpu-bundle/cache/deposit-*.bin > /dev/null 2>&1 || { cat "$out/bundle.log"; echo "the bundle carries no deposit"; exit 1; }
[ -x "$build/gpu-bundle/lib/ld-linux-x86-64.so.2" ] && [ -e "$build/gpu-bundle/lib/libc.so.6" ] ||
  { ls "$build/gpu-bundle/lib"; echo "the bundle lacks the C library or its loader"; exit 1; }
# (a sanitizer's options go through when the tests run under one: they are the harness's,
# not the machine's; with the full stack of each allocation, so that tests/lsan.supp names
# PoCL's kernel cache, which its worker threads fill in the fresh HOME)
keep=()
for v in ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS TSAN_OPTIONS; do
  if [ -n "${!v:-}" ]; then keep+=("$v=${!v}"); fi
done
if [ -n "${ASAN_OPTIONS:-}" ]; then keep+=("ASAN_OPTIONS=$ASAN_OPTIONS:fast_unwind_on_malloc=0"); fi
env -i PATH=/usr/bin:/bin HOME="$out" "${keep[@]}" bash "$src/scripts/gpu-check" --build "$build" --out "$out/run" --quick \
  --budget 600 > "$out/run.log" 2>&1 || { cat "$out/run.log"; echo "gpu-check under env -i failed"; exit 1; }
"$py" - "$out/run/gpu-check.json" <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
parts = [l["part"] for l in lines]
assert parts[0] == "devices" and parts[-1] == "all", parts
assert all(e["pass"] for e in lines[-1]["equivalence"]), lines[-1]["equivalence"]
# the coupled part started from the bundle's deposit, not one made there
assert lines[-1]["coupled_case"]["deposit_seconds"] < 1.0, lines[-1]["coupled_case"]
print("bundle under env -i ok:", parts)
PY
