#!/bin/sh
# One command-line case of an example, run as a user would:
#   cli_case.sh EXIT STDERR_REGEX OUT_DIR COMMAND [ARG...]
# Passes when COMMAND exits with EXIT and
#  - EXIT 0: stdout holds the usage ("Usage:" or the expected text) and stderr is empty;
#  - otherwise: stderr is exactly one line matching the extended regex STDERR_REGEX;
#  - OUT_DIR ("-" for none) holds no file afterwards, hidden temporaries included.
expected=$1 regex=$2 out=$3
shift 3
err=$(mktemp) && std=$(mktemp) || exit 1
trap 'rm -f "$err" "$std"' EXIT
"$@" >"$std" 2>"$err"
code=$?
fail() { echo "FAIL: $*"; echo "--- stdout (head)"; head -5 "$std"; echo "--- stderr"; cat "$err"; exit 1; }
[ "$code" -eq "$expected" ] || fail "exit code $code, expected $expected"
if [ "$expected" -eq 0 ]; then
  [ -s "$err" ] && fail "stderr not empty"
  grep -Eq -- "$regex" "$std" || fail "stdout does not match '$regex'"
else
  lines=$(wc -l <"$err")
  [ "$lines" -eq 1 ] || fail "stderr has $lines lines, expected 1"
  grep -Eq -- "$regex" "$err" || fail "stderr does not match '$regex'"
fi
if [ "$out" != "-" ] && [ -d "$out" ]; then
  left=$(ls -A "$out")
  [ -z "$left" ] || fail "files left in $out: $left"
fi
echo "ok: exit $code; $(head -1 "$err")"
