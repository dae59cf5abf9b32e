#!/usr/bin/env bash
# Writes docs/parking.md and docs/figures/parking_maneuvers.png: the parking built-ins of issue 18
# against their issue-10 settings and the faithful mode on three plants, and 20 seeded random
# start/goal pairs per scenario and plant (scripts/make_parking.py). Not run in CI.
#   usage: bash scripts/make_parking.sh [--jobs 2]   (after scripts/setup.sh)
#   NHTRACK_BIN=path/to/nhtrack to use another build.
# The run directories (trace.csv, summary.json, the command line in <run>.log) stay in
# out/parking/ so that every number can be traced back to its run.
set -euo pipefail
cd "$(dirname "$0")/.."
exec /usr/bin/python3 scripts/make_parking.py --bin "${NHTRACK_BIN:-build/nhtrack}" --out out/parking "$@"
