#!/usr/bin/env bash
# System test of the vendors' own round-trip tools of bench/dds (run_dds_bench.sh sets the API
# beside them): their usage errors, then for each vendor and delivery (waitset, listener) a pong
# and a ping of 50 round trips on a domain of their own, inside a private network namespace, that
# must print the p50 / p90 line of all 50. Times are only printed, never checked.
# usage: dds_pingpong_test.sh BENCH_DIR SOURCE_DIR
set -uo pipefail

bench=$1
root=$2
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

for tool in cyclone_pingpong fastdds_pingpong; do
  "$bench/$tool" --help >/dev/null || fail "$tool --help"
  for bad in "" "ping" "ping 7 x 10" "ping 7 0 10 poll" "pong 7 0" "pong 300" "serve 7"; do
    # shellcheck disable=SC2086
    "$bench/$tool" $bad >/dev/null 2>&1
    rc=$?
    [ "$rc" -eq 2 ] || fail "$tool $bad: exit code $rc, expected 2 (usage)"
  done
done

domain=130
for tool in cyclone_pingpong fastdds_pingpong; do
  for delivery in waitset listener; do
    out=$("$root/tests/netns_run.sh" sh -c "
      '$bench/$tool' pong $domain 30 $delivery & pong=\$!
      '$bench/$tool' ping $domain 0 50 $delivery; rc=\$?
      kill \$pong; wait \$pong 2>/dev/null
      exit \$rc" 2>&1)
    rc=$?
    echo "$tool $delivery: $out"
    [ "$rc" -eq 0 ] || fail "$tool ping ($delivery): exit code $rc"
    echo "$out" | grep -Eq '^p50_us=[0-9.]+ p90_us=[0-9.]+ n=50$' || fail "$tool ping ($delivery): no p50/p90 line of 50 round trips"
    domain=$((domain + 1))
  done
done

[ "$failures" -eq 0 ] && echo "dds_pingpong_test: all passed"
[ "$failures" -eq 0 ]
