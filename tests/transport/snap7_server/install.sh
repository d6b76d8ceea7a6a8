#!/usr/bin/env bash
# Installs node-snap7 (built from source: needs node, npm, g++, make, python3)
# into this folder, for the rlc transport tests (ctest label s7).
# Idempotent: does nothing when node-snap7 already loads.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

if node -e "require('node-snap7')" >/dev/null 2>&1; then
  echo "install.sh: node-snap7 already installed in $(pwd)"
  exit 0
fi

for tool in node npm g++ make python3; do
  command -v "$tool" >/dev/null 2>&1 || {
    echo "install.sh: '$tool' not found (apt-get install nodejs npm g++ make python3)" >&2
    exit 1
  }
done

# Build from source: skip prebuild-install's binary download (npm warns about
# the unknown "build-from-source" config; prebuild-install reads it), and point
# node-gyp at the installed Node headers when present (no header download).
export npm_config_build_from_source=true
if [ -f /usr/include/node/node.h ]; then
  export npm_config_nodedir=/usr
else
  echo "install.sh: no Node headers in /usr/include/node; node-gyp will try to download them" \
       "(on Debian's own nodejs: apt-get install libnode-dev)" >&2
fi
npm install --no-audit --no-fund --no-package-lock

node -e "const s = require('node-snap7'); new s.S7Server();"
echo "install.sh: node-snap7 installed in $(pwd)"
