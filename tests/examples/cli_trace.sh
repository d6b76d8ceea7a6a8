#!/bin/sh
# The trace of a long run, on the built-in scenario (gait period
# 2 pi / 2.094 rad/s, dt 1 ms, speed factor 1):
#   every  --trace-every 10 writes row 1, 11, 21, ... of the full trace: 1/10 of
#          the periods, counted from the gait period and dt (not from the run);
#   none   --no-trace writes no trace.csv (a previous run's is removed) and
#          summary.json says so; the other files are those of the full run.
#   cli_trace.sh every|none PAPER_REPRODUCTION WORK_DIR
mode=$1 exe=$2 dir=$3/trace_$1
cycles=3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$dir" && mkdir -p "$dir/full" "$dir/run" || exit 1
"$exe" --cycles $cycles --out "$dir/full" >/dev/null || fail "full run failed"

# The periods of $cycles cycles: the phase clock starts a cycle every
# 2 pi / omega seconds, one period every dt, so ceil(cycles * T / dt) periods.
periods=$(awk -v c=$cycles 'BEGIN { p = c * (8 * atan2(1, 1) / 2.094) / 0.001;
                                    n = int(p); if (n < p) n++; print n }')
full_rows=$(($(wc -l <"$dir/full/trace.csv") - 1))
[ "$full_rows" -eq "$periods" ] || fail "full trace has $full_rows rows, expected $periods periods"

json() { python3 -c "import json, sys; print(json.dumps(json.load(open(sys.argv[1]))$2))" "$1"; }
[ "$(json "$dir/full/summary.json" ".get('trace', 'absent')")" = '"absent"' ] ||
  fail "a plain run's summary.json has a trace key"

case $mode in
every)
  "$exe" --cycles $cycles --trace-every 10 --out "$dir/run" >/dev/null || fail "--trace-every 10 failed"
  rows=$(($(wc -l <"$dir/run/trace.csv") - 1))
  expected=$(((periods + 9) / 10))
  [ "$rows" -eq "$expected" ] || fail "$rows rows, expected ceil($periods / 10) = $expected"
  awk 'NR == 1 || (NR - 2) % 10 == 0' "$dir/full/trace.csv" | cmp -s - "$dir/run/trace.csv" ||
    fail "the rows are not the full trace's 1st, 11th, 21st, ..."
  [ "$(json "$dir/run/summary.json" "['trace']['every_n_periods']")" = 10 ] ||
    fail "summary.json trace.every_n_periods is not 10"
  [ "$(json "$dir/run/summary.json" "['trace']['rows']")" = "$rows" ] ||
    fail "summary.json trace.rows is not the file's $rows rows"
  ;;
none)
  echo "a previous run's trace" >"$dir/run/trace.csv"
  "$exe" --cycles $cycles --no-trace --out "$dir/run" >/dev/null || fail "--no-trace failed"
  [ ! -e "$dir/run/trace.csv" ] || fail "trace.csv written or left"
  left=$(ls -A "$dir/run" | tr '\n' ' ')
  [ "$left" = "cycles.csv scenario.toml summary.json " ] || fail "files in the folder: $left"
  [ "$(json "$dir/run/summary.json" "['trace']")" = '{"every_n_periods": null, "file": null, "rows": 0}' ] ||
    fail "summary.json trace is $(json "$dir/run/summary.json" ".get('trace')")"
  ;;
*) fail "mode $mode" ;;
esac
# Thinning the trace changes nothing else.
cmp -s "$dir/full/cycles.csv" "$dir/run/cycles.csv" || fail "cycles.csv differs from the full run's"
[ "$(json "$dir/full/summary.json" "['controllers']")" = "$(json "$dir/run/summary.json" "['controllers']")" ] ||
  fail "summary.json's controllers differ from the full run's"
echo "ok: $mode, $periods periods"
