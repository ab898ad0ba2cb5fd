#!/usr/bin/env bash
# The main job on a new machine: installs dependencies, builds, and runs the default deployment:
# the wrist crossing (deploy/wrist-crossing.xml), the whole component graph over DDS in one
# process, lockstep at 1 kHz, recorded to MCAP from its first cycle. It prints every component's
# monitoring figures, the recorder's per-topic counts and the run's metrics table, then draws the
# torque around each region exit from the recording (via singularis analyze).
# Outputs in build/: wrist-crossing.mcap (open it in Foxglove or PlotJuggler),
# wrist-crossing.metrics.json, figures/torque-at-exit-wrist-crossing.png.
# SINGULARIS_DOMAIN_ID picks the DDS domain (default 0), as for every singularis verb. A second
# run replaces the outputs of the first (--overwrite).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
echo "== singularis deploy deploy/wrist-crossing.xml --record build/wrist-crossing.mcap"
build/bin/singularis deploy deploy/wrist-crossing.xml --domain "${SINGULARIS_DOMAIN_ID:-0}" --overwrite \
  --metrics build/wrist-crossing.metrics.json --record build/wrist-crossing.mcap
echo "== figures from the recording"
/usr/bin/python3 tools/plot_figures.py --recording build/wrist-crossing.mcap --bin build/bin/singularis \
  --out build/figures
