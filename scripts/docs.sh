#!/usr/bin/env bash
# The API reference of include/rlc with Doxygen (docs/Doxyfile): HTML in
# DIR/html (default build/docs). Any doc-comment warning fails the build.
#   scripts/docs.sh [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/docs
if [ "${1:-}" = "--out" ]; then out="$2"; shift 2; fi
[ $# -eq 0 ] || { echo "usage: scripts/docs.sh [--out DIR]" >&2; exit 2; }

command -v doxygen >/dev/null 2>&1 || bash scripts/deps.sh doxygen
mkdir -p "$out"
out="$(cd "$out" && pwd)"
rm -f "$out/warnings.log"
status=0
RLC_DOCS_OUT="$out" doxygen docs/Doxyfile || status=$?
if [ -s "$out/warnings.log" ]; then
  cat "$out/warnings.log" >&2
  status=1
fi
if [ "$status" -ne 0 ]; then
  echo "docs: doxygen failed ($(wc -l <"$out/warnings.log" 2>/dev/null || echo 0) warning lines)" >&2
  exit 1
fi
echo "docs: $out/html/index.html"
