#!/usr/bin/env bash
# The main job on a new machine: installs dependencies, builds, and runs the default demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
# Default job: the PUMA 560 model at the toolbox's nominal pose qn, then near the wrist singularity.
echo "== singularis model at qn = [0, pi/4, pi, 0, pi/4, 0]"
build/bin/singularis model --q 0,0.7853981633974483,3.141592653589793,0,0.7853981633974483,0
