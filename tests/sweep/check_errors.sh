#!/usr/bin/env bash
# Bad sweep files exit 2 with a message naming the sweep file and what is wrong; values that
# would reach outside the sweep folder become harmless folder names.
# usage: check_errors.sh RUNOUT SOURCE_DIR OUT_DIR
set -euo pipefail
runout=$1 src=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
base="$src/configs/tiny.toml"

# bad NAME 'MESSAGE REGEX' <<< SWEEP_TEXT: the sweep must exit 2 naming the file and matching
bad() {
  local name=$1 want=$2 f="$out/$1.toml" rc=0
  cat > "$f"
  "$runout" sweep "$f" --out "$out/o_$name" --check > "$out/$name.log" 2>&1 || rc=$?
  [ $rc -eq 2 ] || { cat "$out/$name.log"; fail "$name: exit $rc, not 2"; }
  grep -q "$f" "$out/$name.log" || { cat "$out/$name.log"; fail "$name: message does not name the sweep file"; }
  grep -q -E "$want" "$out/$name.log" || { cat "$out/$name.log"; fail "$name: message does not match '$want'"; }
  [ ! -e "$out/o_$name" ] || fail "$name: wrote an output folder"
}
bad unknown_key "bed.slop_deg.*did you mean 'bed.slope_deg'" <<EOF2
base = "$base"
[vary]
"bed.slop_deg" = [0.0, 5.0]
EOF2
bad out_of_range "bed.slope_deg = 50.0.*out of range.*allowed: in \[0, 45\)" <<EOF2
base = "$base"
[vary]
"bed.slope_deg" = [0.0, 50.0]
EOF2
bad wrong_type "fluid.enabled.*not true or false" <<EOF2
base = "$base"
[vary]
"fluid.enabled" = [false, "yes"]
EOF2
bad keep_fields "sweep key 'keep_fields' = 'no' is not true or false; allowed" <<EOF2
base = "$base"
keep_fields = "no"
[vary]
"bed.slope_deg" = [0.0, 5.0]
EOF2
bad empty_list "not a non-empty list" <<EOF2
base = "$base"
[vary]
"bed.slope_deg" = []
EOF2
bad not_a_list "not a non-empty list" <<EOF2
base = "$base"
[vary]
"bed.slope_deg" = 5.0
EOF2
bad no_vary "needs a \[vary\] table" <<EOF2
base = "$base"
EOF2
bad no_base "'base' is missing" <<EOF2
[vary]
"bed.slope_deg" = [0.0]
EOF2
bad missing_base "no config file at" <<EOF2
base = "no-such-config.toml"
[vary]
"bed.slope_deg" = [0.0]
EOF2
bad unknown_top "unknown sweep key 'vari'" <<EOF2
base = "$base"
vari = 1
[vary]
"bed.slope_deg" = [0.0]
EOF2
bad bad_set "\[set\] key 'run.t_edn'.*did you mean 'run.t_end'" <<EOF2
base = "$base"
[set]
"run.t_edn" = 1.0
[vary]
"bed.slope_deg" = [0.0]
EOF2
bad syntax "TOML syntax error" <<EOF2
base = "$base"
[vary
EOF2
# a case that fails the run --check checks (grains too small for the lattice)
bad case_check "case 1 .*fluid.dx = 0.001.*fluid.max_mach" <<EOF2
base = "$base"
[vary]
"fluid.dx" = [2.5e-4, 1.0e-3]
EOF2

# path-escaping values: folder names stay inside the sweep folder
san="$out/sanitize.toml"
cat > "$san" <<EOF2
base = "$base"
[set]
"run.t_end" = 0.05
"fluid.enabled" = false
[vary]
"setup.cache_dir" = ["../../escape", "/abs/path", "..", "a\u0001b c"]
EOF2
"$runout" sweep "$san" --out "$out/san" --check > "$out/san_check.log"
names=$(sed -n 's/^ *[0-9]* \([^:]*\):.*/\1/p' "$out/san_check.log")
[ "$(echo "$names" | wc -l)" -eq 4 ] || fail "sanitize: $(cat "$out/san_check.log")"
while read -r n; do
  case "$n" in */* | *..* | .* ) fail "unsafe case folder name '$n'" ;; esac
  printf '%s' "$n" | LC_ALL=C grep -q '[^A-Za-z0-9._+~-]' && fail "unsafe character in '$n'"
done <<< "$names"
# run the first case (cache_dir ../../escape, relative to the working folder a/b): its run
# folder is inside the sweep folder
mkdir -p "$out/cwd/a/b"
(cd "$out/cwd/a/b" && "$runout" sweep "$san" --out "$out/san" --case 0 > "$out/san_run.log" 2>&1) ||
  { cat "$out/san_run.log"; fail "sanitize: case 0 failed"; }
first=$(echo "$names" | head -1)
[ -f "$out/san/$first/summary.json" ] || fail "sanitize: no $out/san/$first/summary.json"
[ "$(find "$out/san" -mindepth 1 -maxdepth 1 -type d | wc -l)" -eq 1 ] || fail "sanitize: unexpected folders in $out/san"
echo "sweep errors: 12 bad sweep files exit 2 naming the file; 4 path-escaping values sanitized"

# a failing case (its deposit cache cannot be made: exit 4) is recorded, the others run, the
# sweep exits 1
fl="$out/failing.toml"
cat > "$fl" <<EOF2
base = "$base"
[set]
"run.t_end" = 0.05
"fluid.enabled" = false
[vary]
"setup.cache_dir" = ["/dev/null/cache", "cache_ok"]
EOF2
rc=0
(cd "$out/cwd" && "$runout" sweep "$fl" --out "$out/fail" > "$out/fail.log" 2>&1) || rc=$?
[ $rc -eq 1 ] || { cat "$out/fail.log"; fail "a sweep with a failing case exited $rc, not 1"; }
row0=$(sed -n 2p "$out/fail/sweep.csv" | cut -d, -f5-7)
row1=$(sed -n 3p "$out/fail/sweep.csv" | cut -d, -f5-7)
[ "$row0" = "failed,ran,4" ] || fail "failing case row: $row0"
[ "${row1%,*}" = "done,ran" ] || fail "second case row: $row1"
grep -q "cannot" "$out/fail/$(sed -n 2p "$out/fail/sweep.csv" | cut -d, -f2)/log.txt" || fail "no error in the failed case's log.txt"
echo "sweep errors: a failing case is recorded with its exit code, the sweep goes on and exits 1"
