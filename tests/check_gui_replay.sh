#!/usr/bin/env bash
# `runout gui RUN_DIR ...` replays saved runs under a virtual X server: two --seek times give
# different windows, a dry and a submerged run side by side (and `runout render --compare`
# of the pair), and a missing run, a damaged run.h5 or a live-run option are refused before
# any window opens.
# usage: check_gui_replay.sh RUNOUT XVFB_RUN CHECK_PNG CONFIG WORK
set -euo pipefail
runout=$1 xvfb=$2 check_png=$3 config=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
sets=(--set run.t_end=0.6 --set output.frame_every=0.1 --threads 1)
"$runout" -q run "$config" --out "$work/submerged" "${sets[@]}"
"$runout" -q run "$config" --out "$work/dry" "${sets[@]}" --set fluid.enabled=false
shot() {  # png args...
  local png=$1
  shift
  "$xvfb" -a -s "-screen 0 1920x1080x24" "$runout" gui "$@" --exit-after-frames 8 --screenshot "$png"
  "$check_png" "$png" 1600 900
}
shot "$work/early.png" "$work/submerged" --seek 0.1
shot "$work/late.png" "$work/submerged" --seek 0.5
if cmp -s "$work/early.png" "$work/late.png"; then echo "FAIL: --seek 0.1 and 0.5 show the same window"; exit 1; fi
echo "replay: --seek 0.1 and --seek 0.5 differ"
shot "$work/both.png" "$work/dry" "$work/submerged" --seek 0.4
echo "replay: dry and submerged side by side"

# the same pair as one panel for lectures: PNG frames and one MP4, in step
"$runout" -q render "$work/dry" --compare "$work/submerged" --field vorticity --width 320 --height 360 --video --frames \
  --out "$work/compare"
n=$(ls "$work"/compare/frames/compare_vorticity_*.png | wc -l)
[ "$n" -ge 6 ] || { echo "FAIL: render --compare: $n frames"; exit 1; }
v=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=width,height,nb_read_frames -of csv=p=0 \
  "$work/compare/compare_vorticity.mp4")
[ "$v" = "320,360,$n" ] || { echo "FAIL: render --compare: mp4 $v, want 320,360,$n"; exit 1; }
echo "render --compare: $n frames and an MP4 of 320x360"

expect() {  # code what args...
  local code=$1 what=$2
  shift 2
  local rc=0
  "$runout" gui "$@" --exit-after-frames 1 --screenshot "$work/never.png" 2> "$work/err" || rc=$?
  [ "$rc" = "$code" ] || { echo "FAIL: $what: exit $rc, want $code: $(cat "$work/err")"; exit 1; }
  [ ! -e "$work/never.png" ] || { echo "FAIL: $what: a window opened"; exit 1; }
  echo "replay: $what: exit $rc: $(cat "$work/err")"
}
expect 4 "a missing run" "$work/nothing"
mkdir -p "$work/damaged" && head -c 4000 "$work/submerged/run.h5" > "$work/damaged/run.h5"
expect 4 "a damaged run.h5" "$work/damaged"
expect 2 "--set on a replay" "$work/submerged" --set bed.slope_deg=5
