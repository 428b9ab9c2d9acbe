#!/usr/bin/env bash
# Regenerates docs/RESULTS.md (and docs/figures/) from runs: Table I, Fig. 4 and Fig. 5 of the
# paper and arrival on seeded worlds, each by its `fgctl bench` command in one process, then the
# services over loopback DDS (`fgctl bench services`, in a private network namespace) and the DDS
# API beside the vendor's own round trip (bench/dds/run_dds_bench.sh, needs ddsperf). Builds first
# (scripts/build.sh) unless FGCTL names an fgctl binary to use. Takes about an hour, arrival most of
# it; progress goes to stderr.
# usage: bash scripts/results.sh [extra options for every bench command, e.g. --quiet]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${FGCTL:-}" ]; then
  bash scripts/build.sh
  FGCTL=build/bin/fgctl
fi
out="out/results-$(date +%Y%m%d-%H%M%S)"
# Exit code 4 (a constraint was violated) is reported by the page itself; anything else stops here.
run() {
  local rc=0
  tests/netns_run.sh "$FGCTL" bench "$@" --results docs/RESULTS.md || rc=$?
  [ "$rc" -eq 0 ] || [ "$rc" -eq 4 ] || exit "$rc"
}
run table1 --nmpc-alone --out "$out/table1" "$@"
run fig4 --out "$out/fig4" "$@"
run fig5 --out "$out/fig5" "$@"
run arrival --out "$out/arrival" "$@"
run convergence "$@"
run services --out "$out/services" "$@"
sh bench/dds/run_dds_bench.sh --results docs/RESULTS.md >/dev/null
echo "results: wrote docs/RESULTS.md and docs/figures/ (runs under $out/)" >&2
