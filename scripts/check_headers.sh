#!/usr/bin/env bash
# Every public header compiles on its own, warning-free, with the given
# compiler: scripts/check_headers.sh [g++|clang++]
set -euo pipefail
cd "$(dirname "$0")/.."
cxx="${1:-clang++}"
flags=(-std=c++20 -Wall -Wextra -Wpedantic -Werror -fsyntax-only -Iinclude -isystem /usr/include/eigen3)
count=0
for header in $(find include/rlc -name '*.hpp' | sort); do
  echo "#include \"${header#include/}\"" | "$cxx" "${flags[@]}" -x c++ - \
    || { echo "check_headers: $header does not compile on its own with $cxx" >&2; exit 1; }
  count=$((count + 1))
done
echo "check_headers: $count headers compile on their own with $cxx"
