#!/usr/bin/env bash
# Every test: set up, build, run CTest (unit and system tests). Extra arguments go to ctest
# (e.g. -L unit, -R Dsm).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build
exec ctest --output-on-failure --timeout 600 "$@"
