# Sourced by the device checks. stop_part_way DIR COMMAND...: runs COMMAND --out DIR (a
# `runout run`) in the background, sends it SIGTERM once its series.csv has 8 lines, and fails
# the check unless it stopped with a checkpoint (exit 143).
stop_part_way() {
  local dir="$1"
  shift
  "$@" --out "$dir" >&2 &
  local pid=$!
  for _ in $(seq 1 300); do
    [ -f "$dir/series.csv" ] && [ "$(wc -l < "$dir/series.csv")" -ge 8 ] && break
    kill -0 $pid 2>/dev/null || break
    sleep 0.1
  done
  kill -TERM $pid 2>/dev/null || true
  local rc=0
  wait $pid || rc=$?
  [ "$rc" = 143 ] && [ -f "$dir/checkpoint.h5" ] || { echo "the run in $dir did not stop with a checkpoint (exit $rc)"; exit 1; }
}
