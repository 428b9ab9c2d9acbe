#!/usr/bin/env bash
# The main job: set up, build, and fly the Fig. 3 scenario of the paper. Extra arguments go to
# `fgctl sim` (e.g. --controller, --out, --json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
exec build/bin/fgctl sim --scenario deploy/scenarios/paper_fig3.textproto --controller erg-psc "$@"
