#!/bin/sh
# Request -> reply through fgnmpc's DDS API beside Cyclone DDS's own ddsperf ping/pong, like for
# like: two processes, samples of about the same size (400 bytes), a waitset on each side (our API's
# way of waiting; ddsperf's default, a listener, is shown too) and the same paces: back to back,
# 1 kHz (about a lockstep run's) and 50 Hz (every hop wakes a sleeping process, as in real time).
# Everything runs inside one private network namespace (tests/netns_run.sh) with the loopback-only
# configuration, and is bounded: each ddsperf case runs DURATION seconds.
#   bench/dds/run_dds_bench.sh [--results FILE] [DURATION_S]
# (from the repository root, after scripts/build.sh). --results rewrites the "dds" section of FILE
# (docs/RESULTS.md) between its <!-- bench:dds --> markers, or appends it.
set -eu
cd "$(dirname "$0")/../.."
results=""
if [ "${1:-}" = "--help" ]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
if [ "${1:-}" = "--results" ]; then
  [ $# -ge 2 ] || { echo "run_dds_bench: --results needs a file" >&2; exit 2; }
  results=$2
  shift 2
  [ -f "$results" ] || { echo "run_dds_bench: no results page '$results'" >&2; exit 2; }
fi
duration="${1:-4}"
case "$duration" in '' | *[!0-9]* | 0) echo "run_dds_bench: DURATION_S must be a positive whole number of seconds" >&2; exit 2 ;; esac
[ -x build/bench/dds_roundtrip_bench ] || { echo "run_dds_bench: build/bench/dds_roundtrip_bench missing: run scripts/build.sh" >&2; exit 1; }
command -v ddsperf >/dev/null 2>&1 || { echo "run_dds_bench: ddsperf not installed (Debian: cyclonedds-tools)" >&2; exit 1; }
export CYCLONEDDS_URI="file://$PWD/deploy/dds/cyclonedds-loopback.xml"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# Pace by pace, so that all see the machine in the same state: the API's cases, the C API twice,
# the API's Cyclone pair again (A B B A: a drift of the machine's load cancels out of the two
# means), then ddsperf.
: >"$out/api.txt"
: >"$out/ddsperf.txt"
: >"$out/vendor.txt"
api_cases() {
  tests/netns_run.sh build/bench/dds_roundtrip_bench --benchmark_min_time=1 --benchmark_filter="$1" \
    >>"$out/api.txt" 2>"$out/api.err" || { cat "$out/api.err" >&2; exit 1; }
}
for pace in full 1000Hz 50Hz; do
  case $pace in
    full) filter=back_to_back; rate=; hz=0; count=5000 ;;
    1000Hz) filter=paced_1kHz; rate=1000Hz; hz=1000; count=2000 ;;
    50Hz) filter=paced_50Hz; rate=50Hz; hz=50; count=250 ;;
  esac
  echo "run_dds_bench: $pace: the API's Cyclone pair, Cyclone's C API alone twice, the API's Cyclone pair again, the other vendor pairs, ddsperf (waitset, listener; $duration s each)" >&2
  api_cases "/$filter/requester:0/echo:0/"
  tests/netns_run.sh sh -c "
    build/bench/cyclone_pingpong pong 199 120 & pong=\$!
    for round in 1 2; do
      echo \"$pace \$(build/bench/cyclone_pingpong ping 199 $hz $count | sed 's/.*p50_us=\([0-9.]*\).*/\1/')\"
    done
    kill \$pong; wait \$pong 2>/dev/null; true" >>"$out/vendor.txt"
  api_cases "/$filter/requester:0/echo:0/"
  api_cases "/$filter/requester:(1/echo:[01]|0/echo:1)/"
  tests/netns_run.sh sh -c "
    for mode in waitset listener; do
      ddsperf -D $((duration + 2)) pong \$mode >/dev/null 2>&1 &
      sleep 1
      half=\$(ddsperf -D $duration ping $rate size 400 \$mode 2>&1 | grep ' 50% ' | tail -1 | sed 's/.* 50% \([0-9.]*\)us.*/\1/')
      echo \"$pace \$mode \$half\"
      wait
    done; true" >>"$out/ddsperf.txt"
done

# ours: "<pace> <pair> <p50 round trip us>"; ddsperf prints half the round trip ((now - the ping's
# source time) / 2 in its source), so its round trip is twice what it prints.
# Google Benchmark prints counters of 1000 and more with an SI suffix (p50_us=1.02k).
awk '/manual_time/ && /->/ {
       pace = /back to back/ ? "full" : (/1000 Hz/ ? "1000Hz" : "50Hz")
       p50 = ""; pair = ""
       for (i = 1; i <= NF; ++i) {
         if ($i ~ /^p50_us=/) {
           p50 = $i; sub("p50_us=", "", p50)
           if (sub(/k$/, "", p50)) p50 *= 1000
           else if (sub(/M$/, "", p50)) p50 *= 1000000
         }
         if ($i ~ /->/) pair = $i
       }
       if (p50 != "" && pair != "") print pace, pair, p50
     }' "$out/api.txt" >"$out/ours.txt"
# The mean of a case's p50s (the Cyclone pair and the C API ran twice per pace).
ours() { awk -v p="$1" -v q="$2" '$1 == p && $2 == q { sum += $3; n++ } END { if (n) printf "%.1f", sum / n }' "$out/ours.txt"; }
vendor() { awk -v p="$1" '$1 == p && $2 != "" { sum += $2; n++ } END { if (n) printf "%.1f", sum / n }' "$out/vendor.txt"; }
perf_rt() { awk -v p="$1" -v m="$2" '$1 == p && $2 == m && $3 != "" { printf "%.1f", 2 * $3; found = 1 } END { if (!found) printf "–" }' "$out/ddsperf.txt"; }
# Two round trips of the C API at a pace, in ms ("–" when it did not run).
two_round_trips() { awk -v a="$1" 'BEGIN { if (a > 0) printf "%.3f ms", 2 * a / 1000; else printf "–" }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a > 0 && b > 0) printf "%.2f", a / b; else printf "–" }'; }

section="$out/section.md"
{
  echo "## DDS request → reply through the API, beside Cyclone's ddsperf"
  echo
  echo "- command: \`bench/dds/run_dds_bench.sh${results:+ --results $results} $duration\` (generated $(date -u '+%Y-%m-%d %H:%M') UTC)"
  echo "- machine: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores, Linux $(uname -r); shared with other work, so times are noisy"
  echo "- how: \`build/bench/dds_roundtrip_bench\` writes fg/nmpc/request (N = 5; about 400 bytes) through the API and waits for the fg/nmpc/solution of the same seq from \`dds_echo\`, a second process; each case's p50 over 2,000 round trips at 1 kHz, 250 at 50 Hz, or about a second of back-to-back ones; the Cyclone pair and the C API run twice per pace, in the order API, C API, C API, API, and the table gives the mean of each one's two p50s. Cyclone's \`ddsperf ping\`/\`pong\` run the same way with 400-byte samples (its figure is its last one-second interval's). Every case runs in a private network namespace of its own (tests/netns_run.sh), loopback only"
  echo "- the vendor's own round trip for our messages: \`build/bench/cyclone_pingpong\`, the same request and answer through Cyclone's C API alone, idlc's C types of idl/fg_msgs.idl and the request/reply QoS, a waitset on a read condition on each side as our backend has: what the API adds is the ratio of the two. \`ddsperf\` uses its own types and QoS and a thread per reader; it is shown as the vendor's tool reports it"
  echo "- ddsperf prints half the round trip (its source divides now − the ping's source time by 2): the round trips below are twice what it prints"
  echo "- pace: back to back; 1 kHz, a round trip a millisecond with both sides asleep in between (in a lockstep run each service sleeps a few hundred µs between its turns); 50 Hz, where every hop wakes a process asleep for 20 ms, as in real time. A ratio below 1 is the machine's noise: the API makes the C API's calls and its own checks"
  echo
  echo "| pace | API round trip, Cyclone pair [µs] | Cyclone's C API alone, same messages and QoS [µs] | API ÷ C API | ddsperf round trip, waitset [µs] | ddsperf round trip, listener [µs] | API, Fast DDS pair [µs] | API, Cyclone → Fast DDS [µs] | API, Fast DDS → Cyclone [µs] |"
  echo "|---|---|---|---|---|---|---|---|---|"
  worst=0
  complete=yes
  for pace in full 1000Hz 50Hz; do
    c=$(ours "$pace" "cyclonedds->cyclonedds"); v=$(vendor "$pace")
    r=$(ratio "$c" "$v")
    [ "$r" = "–" ] && complete=no
    worst=$(awk -v a="$worst" -v b="$r" 'BEGIN { print (b != "–" && b + 0 > a + 0) ? b : a }')
    label=$pace; [ "$pace" = full ] && label="back to back"; [ "$pace" = 1000Hz ] && label="1 kHz"; [ "$pace" = 50Hz ] && label="50 Hz"
    echo "| $label | ${c:-–} | ${v:-–} | $r | $(perf_rt "$pace" waitset) | $(perf_rt "$pace" listener) | $(ours "$pace" "fastdds->fastdds") | $(ours "$pace" "cyclonedds->fastdds") | $(ours "$pace" "fastdds->cyclonedds") |"
  done
  echo
  echo "| goal | ours | limit | verdict |"
  echo "|---|---|---|---|"
  echo "| the API's round trip ÷ the vendor's own for the same messages and QoS (Cyclone, worst pace; issue #4) | $worst | ≤ 1.20 | $(awk -v a="$worst" -v c="$complete" 'BEGIN { print c != "yes" ? "NOT MEASURED (a pace failed)" : (a > 0 && a <= 1.2) ? "PASS (within the noise of this machine: a 50 Hz p50 moves by about ±20 % from run to run)" : "MISSED" }') |"
  echo
  echo "A state → command → state cycle is four such hops (state, NMPC request, NMPC answer, command): two round trips. Two round trips of Cyclone's C API alone, for our messages and QoS, before any work of ours: $(two_round_trips "$(vendor full)") back to back, $(two_round_trips "$(vendor 1000Hz)") at 1 kHz, $(two_round_trips "$(vendor 50Hz)") at 50 Hz; a lockstep run's hops lie between the first two paces. The services section above gives what DDS adds to the cycle against the goal of 0.3 ms."
} >"$section"

cat "$out/api.txt"
echo
cat "$section"
if [ -n "$results" ]; then
  begin='<!-- bench:dds -->'
  end='<!-- /bench:dds -->'
  if grep -qxF "$begin" "$results"; then
    grep -qxF "$end" "$results" || { echo "run_dds_bench: $results has '$begin' but no '$end' line" >&2; exit 1; }
    awk -v b="$begin" -v e="$end" -v f="$section" '
      $0 == b { print; while ((getline line < f) > 0) print line; skip = 1; next }
      $0 == e { skip = 0 }
      !skip { print }' "$results" >"$out/page.md"
  else
    { cat "$results"; echo; echo "$begin"; cat "$section"; echo "$end"; } >"$out/page.md"
  fi
  cp "$out/page.md" "$results"
  echo "run_dds_bench: wrote the dds section of $results" >&2
fi
