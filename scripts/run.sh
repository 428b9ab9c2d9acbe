#!/usr/bin/env bash
# The main job: set up, build, and fly the Fig. 3 scenario of the paper with the FG-NMPC of
# Algorithm 1 (N = 5), in one process. Extra arguments go to `fgctl sim` (e.g. --controller erg-psc,
# --horizon 60, --out DIR, --json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec build/bin/fgctl sim --scenario deploy/scenarios/paper_fig3.textproto --controller fg-nmpc --horizon 5 "$@"
