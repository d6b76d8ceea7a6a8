#!/usr/bin/env bash
# Installs the Debian packages rlc needs that are missing. Idempotent.
#   scripts/deps.sh [extra-package ...]
set -euo pipefail

packages=(build-essential cmake clang libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
          gnuplot-nox python3 nlohmann-json3-dev libtomlplusplus-dev libmujoco-dev libcli11-dev
          doxygen "$@")
# node and npm run the Snap7 test server; any install of them will do.
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deps: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
