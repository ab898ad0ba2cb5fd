#!/usr/bin/env bash
# Installs every Debian package Singularis needs to build, test and benchmark.
# Idempotent: apt-get skips what is already installed. Needs root (or sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git procps iproute2 util-linux
  libeigen3-dev liburdfdom-dev liburdfdom-headers-dev libconsole-bridge-dev libtinyxml2-dev nlohmann-json3-dev
  libode-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  cyclonedds-dev cyclonedds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libyaml-cpp-dev
  liborocos-kdl-dev
  libxml2-dev libzstd-dev liblz4-dev zlib1g-dev libssl-dev openssl
  python3 python3-numpy python3-matplotlib
  chromium
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} packages present"
fi

# Node.js and the npm packages of the MCAP conformance checker (tools/mcap-check, used by the
# ctest test mcap.conformance_node). npm ci installs exactly what package-lock.json pins; it is
# rerun only when node_modules is missing or older than the lock file.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "setup: installing nodejs npm"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends nodejs npm
fi
# The same for the bridge's client (tools/bridge-check: @foxglove/ws-protocol, ws, the omgidl and
# ros2msg readers, playwright-core for the browser test; used by the ctest tests bridge.* and
# bench/bridge) and for the web view the bridge serves (components/bridge/web: three, urdf-loader,
# @mcap/core, esbuild; bundled at build time). Chromium (above) is Debian's: playwright-core
# drives /usr/bin/chromium and downloads no browser.
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
for CHECK_DIR in tools/mcap-check tools/bridge-check components/bridge/web; do
  CHECK="$ROOT/$CHECK_DIR"
  if [ ! -d "$CHECK/node_modules" ] || [ "$CHECK/package-lock.json" -nt "$CHECK/node_modules" ]; then
    echo "setup: npm ci in $CHECK_DIR"
    npm ci --prefix "$CHECK" --no-audit --no-fund
    touch "$CHECK/node_modules"
  else
    echo "setup: $CHECK_DIR/node_modules is up to date"
  fi
done
