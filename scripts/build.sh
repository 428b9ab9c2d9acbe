#!/usr/bin/env bash
# Sets up the machine (scripts/setup.sh) and builds into build/ (Release): everything, or only the
# targets given (e.g. `bash scripts/build.sh services`: fgctl and the four services, no tests).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
started=$(date +%s)
cmake --build build -j"$(nproc)" "${targets[@]}"
echo "build.sh: ${*:-everything} built in $(( $(date +%s) - started )) s on $(nproc) cores" >&2
