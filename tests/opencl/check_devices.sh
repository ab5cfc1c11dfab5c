#!/usr/bin/env bash
# runout devices: the OpenCL loader is opened at run time, never linked; PoCL (installed by
# scripts/deps) lists a CPU device with doubles; a missing loader and a machine with no
# platform are states, not errors (exit 0, saying why); bench lbm and bench coupled run on
# the device; grains on a device that is not there are refused before a run writes anything.
# usage: check_devices.sh RUNOUT PYTHON OUT_DIR
set -euo pipefail
runout=$1 python=$2 out=$3
rm -rf "$out"
mkdir -p "$out/no-vendors"
fail() { echo "FAIL: $*" >&2; exit 1; }

if ldd "$runout" | grep -q libOpenCL; then fail "runout links libOpenCL: $(ldd "$runout" | grep libOpenCL)"; fi

"$runout" devices --json > "$out/pocl.json" || fail "runout devices --json exited $?"
"$python" - "$out/pocl.json" <<'EOF2'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["loaded"] is True, j
cpu = [d for d in j["devices"] if d["type"] == "cpu" and "Portable Computing Language" in d["platform_name"]]
assert cpu, f"no PoCL CPU device: {j}"
d = cpu[0]
assert d["doubles"] is True and d["global_memory_bytes"] > 0 and d["compute_units"] >= 1, d
print("devices: PoCL", d["name"], "with doubles")
EOF2

RUNOUT_OPENCL_LIBRARY="$out/none/libOpenCL.so.1" "$runout" devices --json > "$out/none.json" ||
  fail "no loader: exit $?"
"$python" -c "
import json, sys
j = json.load(open('$out/none.json'))
assert j['loaded'] is False and j['devices'] == [] and 'cannot open' in j['why'], j
"
RUNOUT_OPENCL_LIBRARY="$out/none/libOpenCL.so.1" "$runout" devices > "$out/none.txt" || fail "no loader (text): exit $?"
grep -q "ocl-icd-libopencl1" "$out/none.txt" || fail "no loader: no install hint: $(cat "$out/none.txt")"

OCL_ICD_VENDORS="$out/no-vendors" "$runout" devices --json > "$out/empty.json" || fail "no platform: exit $?"
"$python" -c "
import json
j = json.load(open('$out/empty.json'))
assert j['loaded'] is True and j['platforms'] == 0 and j['devices'] == [] and 'no OpenCL platform' in j['why'], j
"
echo "devices: no loader and no platform reported, exit 0"

# bench lbm on the device: its JSON names the backend and the device; a device that is not
# there is exit 2 naming what is
"$runout" -q bench lbm --backend opencl --size 61x47 --steps 10 --repeat 1 --json > "$out/bench.json" ||
  fail "bench lbm --backend opencl: exit $?"
"$python" -c "
import json
j = json.load(open('$out/bench.json'))
assert j['backend'] == 'opencl' and j['device_name'] and j['mlups'] > 0 and (j['nx'], j['ny']) == (61, 47), j
"
set +e
"$runout" -q bench lbm --backend opencl --device no-such-device --size 61x47 --steps 2 --repeat 1 2> "$out/nodev.err"
rc=$?
set -e
[ $rc -eq 2 ] || fail "an unknown device: exit $rc, expected 2"
grep -q "no-such-device" "$out/nodev.err" || fail "an unknown device: $(cat "$out/nodev.err")"
echo "devices: bench lbm on the device, an unknown device refused"

# bench coupled with the fluid on the device: its JSON names both; bench dem has no fluid to
# put there: exit 2
"$runout" -q bench coupled --backend opencl --size 300x150 --grains 100 --steps 4 --repeat 1 --float --json \
  > "$out/coupled.json" || fail "bench coupled --backend opencl: exit $?"
"$python" -c "
import json
j = json.load(open('$out/coupled.json'))
assert j['backend'] == 'opencl' and j['device_name'] and j['mlups'] > 0 and j['ratio_to_fluid_alone'] > 0, j
"
set +e
"$runout" -q bench dem --backend opencl --steps 2 --repeat 1 2> "$out/dem.err"
rc=$?
set -e
[ $rc -eq 2 ] || fail "bench dem --backend opencl: exit $rc, expected 2"
grep -q -- '--backend' "$out/dem.err" || fail "bench dem --backend opencl: $(cat "$out/dem.err")"
echo "devices: bench coupled on the device; bench dem refused"

# grains on a device that is not there: exit 2 before anything is written, dry (the grains
# with fluid.backend) or submerged (grains.backend)
config="$(dirname "$0")/../../configs/tiny.toml"
for sets in "fluid.enabled=false fluid.backend=opencl" "grains.backend=opencl"; do
  args=()
  for s in $sets; do args+=(--set "$s"); done
  rm -rf "$out/grains_nodev"
  set +e
  "$runout" -q run "$config" --out "$out/grains_nodev" "${args[@]}" --set fluid.device=no-such-device 2> "$out/grains_nodev.err"
  rc=$?
  set -e
  [ $rc -eq 2 ] || fail "grains on an unknown device ($sets): exit $rc, expected 2"
  grep -q "no-such-device" "$out/grains_nodev.err" || fail "grains on an unknown device: $(cat "$out/grains_nodev.err")"
  [ ! -e "$out/grains_nodev" ] || fail "grains on an unknown device ($sets): the run directory was written"
done
echo "devices: grains on an unknown device refused before anything is written"
