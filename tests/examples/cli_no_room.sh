#!/bin/sh
# An output folder too small for the run: refused before simulating,
# exit 2, one line naming what the outputs need, what is available and the fix,
# no file left; the fix it names (--trace-every N) then fits, and N - 1 does not.
# Uses a 1 MiB tmpfs when mounting is permitted (CI runs as root); otherwise the
# writer's test hook RLC_TEST_FREE_BYTES=1048576 (the free-space figure of a
# 1 MiB disk). Prints which it used.
#   cli_no_room.sh PAPER_REPRODUCTION WORK_DIR
exe=$1 dir=$2/no_room
case_sh="$(dirname "$0")/cli_case.sh"
mkdir -p "$dir" || exit 1
if mount -t tmpfs -o size=1m tmpfs "$dir" 2>/dev/null; then
  echo "no room: 1 MiB tmpfs at $dir"
  trap 'umount "$dir"' EXIT
else
  echo "no room: mount not permitted; injected free space RLC_TEST_FREE_BYTES=1048576"
  rm -rf "$dir" && mkdir -p "$dir" || exit 1
  RLC_TEST_FREE_BYTES=1048576
  export RLC_TEST_FREE_BYTES
fi
fail() { echo "FAIL: $*"; exit 1; }

# Two cycles: ~6000 trace rows, over 1 MB with the scratch rows. 1 MiB is
# 1.0 MB rounded down.
out=$(sh "$case_sh" 2 \
  "^paper_reproduction: not enough space in '$dir': the outputs need about [0-9.]+ MB \(trace.csv with its scratch rows: [0-9.]+ MB\), 1\.0 MB is available; use --trace-every [0-9]+ or --no-trace$" \
  "$dir" "$exe" --cycles 2 --out "$dir") || fail "$out"
echo "$out"
n=$(echo "$out" | sed -n 's/.*use --trace-every \([0-9]*\) or.*/\1/p')
[ -n "$n" ] && [ "$n" -ge 2 ] || fail "no --trace-every N >= 2 in the message"

# The fix it names works, and it is the smallest that does.
"$exe" --cycles 2 --trace-every "$n" --out "$dir" >/dev/null || fail "--trace-every $n was refused"
[ -s "$dir/trace.csv" ] && [ -s "$dir/summary.json" ] || fail "--trace-every $n wrote no trace"
rm -f "$dir/trace.csv" "$dir/summary.json" "$dir/cycles.csv" "$dir/scenario.toml"
sh "$case_sh" 2 "need about .*; use --trace-every $n or" "$dir" \
  "$exe" --cycles 2 --trace-every $((n - 1)) --out "$dir" || fail "--trace-every $((n - 1)) fits"

# 100 000 cycles do not fit even without the trace: refused at once (the case's
# 60 s timeout is far below the ~30 min the run would take).
sh "$case_sh" 2 "the outputs need about [0-9.]+ MB, 1\.0 MB is available; use fewer --cycles" \
  "$dir" "$exe" --cycles 100000 --no-trace --out "$dir" || exit 1
sh "$case_sh" 2 "the outputs need about [0-9.]+ GB .*use fewer --cycles" \
  "$dir" "$exe" --cycles 100000 --out "$dir" || exit 1
