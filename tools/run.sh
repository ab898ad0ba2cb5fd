#!/usr/bin/env bash
# The main job on a new machine: installs dependencies, builds, and runs the default job.
# For now (before the DDS deployments): the PUMA 560 model at the nominal pose, then every
# controller on every scenario against the ODE plant, printed as the comparison table.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
echo "== singularis model at qn = [0, pi/4, pi, 0, pi/4, 0]"
build/bin/singularis model --q 0,0.7853981633974483,3.141592653589793,0,0.7853981633974483,0
echo "== singularis sim --compare (every controller on every scenario, ODE plant at 1 kHz)"
build/bin/singularis sim --compare
