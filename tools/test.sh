#!/usr/bin/env bash
# The whole test suite on a new machine: installs dependencies, builds, runs ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 600
