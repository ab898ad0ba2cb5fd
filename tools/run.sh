#!/usr/bin/env bash
# The main job on a new machine: installs dependencies, builds, and runs the default deployment:
# the wrist crossing (deploy/wrist-crossing.xml), the whole component graph over DDS in one
# process, lockstep at 1 kHz. It prints the monitoring table of every component and the run's
# metrics table; the metrics JSON is left in build/wrist-crossing.metrics.json.
# SINGULARIS_DOMAIN picks the DDS domain (default 0).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
echo "== singularis deploy deploy/wrist-crossing.xml"
build/bin/singularis deploy deploy/wrist-crossing.xml --domain "${SINGULARIS_DOMAIN:-0}" \
  --metrics build/wrist-crossing.metrics.json
