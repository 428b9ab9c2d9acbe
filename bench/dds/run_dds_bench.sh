#!/bin/sh
# Runs the DDS round-trip benchmark and, for comparison, Cyclone DDS's ddsperf ping/pong, both
# confined to loopback: inside a private network namespace (tests/netns_run.sh) and with the
# loopback-only configuration (CYCLONEDDS_URI for ddsperf). Bounded: ddsperf runs DURATION seconds.
#   bench/dds/run_dds_bench.sh [DURATION_S]   (from the repository root, after scripts/build.sh)
set -eu
cd "$(dirname "$0")/../.."
duration="${1:-5}"
export CYCLONEDDS_URI="file://$PWD/deploy/dds/cyclonedds-loopback.xml"
echo "== fgnmpc request/reply through the API (median of 5 repetitions)"
tests/netns_run.sh build/bench/dds_roundtrip_bench --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_min_time=1
if ! command -v ddsperf >/dev/null 2>&1; then
  echo "ddsperf not installed (cyclonedds-tools); skipping the comparison" >&2
  exit 0
fi
echo "== Cyclone ddsperf ping/pong on loopback, ${duration} s (round trip; full rate, then 50 Hz)"
tests/netns_run.sh sh -c "
  ddsperf -D $((duration + 2)) pong >/dev/null 2>&1 &
  sleep 1
  ddsperf -D $duration ping 2>&1 | tail -3
  wait
  ddsperf -D $((duration + 2)) pong >/dev/null 2>&1 &
  sleep 1
  ddsperf -D $duration ping 50Hz 2>&1 | tail -3
  wait"
