#!/usr/bin/env bash
# The multi-host harness: every service of deploy/docker-compose.yml in a network namespace of its
# own, each with its own address on one private bridge (10.77.0.0/24; the bridge lives in a hub
# namespace of its own, so no real interface of the machine is ever part of it), DDS by unicast to
# the other namespaces' addresses with multicast off (deploy/dds/<vendor>-multihost.xml, filled in
# per namespace), the scenario flown in real time and every topic recorded. On request it cuts one
# namespace's link mid-flight and restores it.
#
#   deploy/netns/fgnet.sh --out DIR [--scenario FILE] [--vendor cyclonedds|fastdds]
#                         [--cut SERVICE@T+D] [--domain N] [--bin DIR] [--nmpc-deadline-ms MS]
#
#   --cut nmpc@6+3   takes the nmpc namespace's link down 6 s into the flight, up again 3 s later
#   FG_<SERVICE>_VENDOR (e.g. FG_NMPC_VENDOR=fastdds) picks one service's vendor, as in docker-compose
#
# DIR gets record.fgrec, its report (summary.json, trajectory.csv, report.txt: `fgctl report`), logs/<service>.log,
# dds/<service>.xml (each namespace's DDS configuration) and events.tsv (each link's down and up,
# in seconds of flight time, read off the wall clock from the plant's first step; ±20 ms).
# Needs root (ip netns). Exit codes: 0 flown and reported, 1 failed, 2 usage, 3 namespaces refused.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
usage() { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; }

out="" scenario="$root/deploy/scenarios/paper_fig3.textproto" vendor=cyclonedds cut="" domain=0
bin="$root/build/bin" deadline_ms=15
while [ "$#" -gt 0 ]; do
  case "$1" in
    --out) out=${2:?--out needs a value}; shift 2 ;;
    --scenario) scenario=${2:?--scenario needs a value}; shift 2 ;;
    --vendor) vendor=${2:?--vendor needs a value}; shift 2 ;;
    --cut) cut=${2:?--cut needs a value}; shift 2 ;;
    --domain) domain=${2:?--domain needs a value}; shift 2 ;;
    --bin) bin=${2:?--bin needs a value}; shift 2 ;;
    --nmpc-deadline-ms) deadline_ms=${2:?--nmpc-deadline-ms needs a value}; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "fgnet: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
fail_usage() { echo "fgnet: $1" >&2; exit 2; }
[ -n "$out" ] || fail_usage "--out DIR is required"
[ -f "$scenario" ] || fail_usage "--scenario: no file '$scenario'"
case "$vendor" in cyclonedds|fastdds) ;; *) fail_usage "--vendor: unknown '$vendor' (known: cyclonedds, fastdds)" ;; esac
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || fail_usage "--domain: must be 0..232"
for b in fg_plant_sim fg_perception fg_governor fg_nmpc fgctl; do
  [ -x "$bin/$b" ] || fail_usage "--bin: no executable '$bin/$b' (build first: bash scripts/build.sh)"
done
services=(plant perception governor nmpc recorder mission)
cut_service="" cut_at="" cut_for=""
if [ -n "$cut" ]; then
  [[ "$cut" =~ ^([a-z]+)@([0-9]+(\.[0-9]+)?)\+([0-9]+(\.[0-9]+)?)$ ]] ||
    fail_usage "--cut: '$cut' is not SERVICE@T+D (e.g. nmpc@6+3)"
  cut_service=${BASH_REMATCH[1]} cut_at=${BASH_REMATCH[2]} cut_for=${BASH_REMATCH[4]}
  [[ " ${services[*]} " == *" $cut_service "* ]] || fail_usage "--cut: unknown service '$cut_service' (known: ${services[*]})"
fi
if [ "$(id -u)" -ne 0 ] || ! ip netns add "fgnet-probe-$$" 2>/dev/null; then
  echo "fgnet: network namespaces refused here (needs root and ip netns)" >&2
  exit 3
fi
ip netns del "fgnet-probe-$$"

mkdir -p "$out/logs" "$out/dds"
out=$(cd "$out" && pwd)
prefix="fgnet$$"
hub="$prefix-hub"
declare -A address pid
for i in "${!services[@]}"; do address[${services[$i]}]="10.77.0.$((i + 2))"; done

cleanup() {
  local status=$?
  for s in "${services[@]}"; do
    [ -n "${pid[$s]:-}" ] && kill -KILL "${pid[$s]}" 2>/dev/null || true
  done
  wait 2>/dev/null || true
  for s in "${services[@]}" hub; do ip netns del "$prefix-$s" 2>/dev/null || true; done
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# The bridge in the hub namespace; one veth pair per service namespace, created inside the hub (the
# machine's own namespace never holds one of them).
ip netns add "$hub"
ip -n "$hub" link set lo up
ip -n "$hub" link add br0 type bridge
ip -n "$hub" link set br0 up
for s in "${services[@]}"; do
  ns="$prefix-$s"
  ip netns add "$ns"
  ip -n "$hub" link add "v-$s" type veth peer name eth0 netns "$ns"
  ip -n "$hub" link set "v-$s" master br0 up
  ip -n "$ns" link set lo up
  ip -n "$ns" addr add "${address[$s]}/24" dev eth0
  ip -n "$ns" link set eth0 up
  # ARP probes 100 ms apart, not the kernel's 1 s: an address a service sent to while its link was
  # cut stays INCOMPLETE, and with 1 s between probes that alone held the NMPC's answers back for up
  # to 1 s after the link came back (seen with both vendors).
  ip netns exec "$ns" sysctl -qw net.ipv4.neigh.eth0.retrans_time_ms=100
done

# Each namespace's DDS configuration: the multi-host template with its own address and every other
# namespace's address as a peer (the template's PEER_ADDRESS_1 line, once per peer).
service_vendor() {
  local name="FG_${1^^}_VENDOR"
  echo "${!name:-$vendor}"
}
for s in "${services[@]}"; do
  v=$(service_vendor "$s")
  case "$v" in cyclonedds|fastdds) ;; *) echo "fgnet: FG_${s^^}_VENDOR: unknown vendor '$v'" >&2; exit 2 ;; esac
  peers=""
  for p in "${services[@]}"; do [ "$p" = "$s" ] || peers="$peers ${address[$p]}"; done
  awk -v local="${address[$s]}" -v peers="$peers" '
    /PEER_ADDRESS_1/ { n = split(peers, list, " "); for (i = 1; i <= n; ++i) { line = $0; sub(/PEER_ADDRESS_1/, list[i], line); gsub(/LOCAL_ADDRESS/, local, line); print line } next }
    /PEER_ADDRESS_[0-9]/ { next }
    { gsub(/LOCAL_ADDRESS/, local); print }
  ' "$root/deploy/dds/$v-multihost.xml" > "$out/dds/$s.xml"
done

start() {  # start SERVICE COMMAND...: the command in the service's namespace, its log in logs/
  local s=$1
  shift
  ip netns exec "$prefix-$s" env FG_DDS_VENDOR="$(service_vendor "$s")" "$@" \
    --domain "$domain" --dds-config "$out/dds/$s.xml" > "$out/logs/$s.log" 2>&1 &
  pid[$s]=$!
}
start recorder "$bin/fgctl" record --out "$out/record.fgrec" --scenario "$scenario" --mode realtime --quiet
start perception "$bin/fg_perception" --scenario "$scenario"
start nmpc "$bin/fg_nmpc" --scenario "$scenario"
start governor "$bin/fg_governor" --scenario "$scenario" --nmpc-deadline-ms "$deadline_ms" --rt-priority 20
start plant "$bin/fg_plant_sim" --scenario "$scenario" --mode realtime --wait-for-readers 3 --rt-priority 20
start mission "$bin/fgctl" topic pub fg/mission/target --scenario "$scenario" --wait 120 --linger 5
echo "fgnet: 6 namespaces on 10.77.0.0/24 (prefix $prefix), vendor $vendor, domain $domain; logs in $out/logs" >&2

# Flight time 0 is the plant's first step: it logs "realtime, N steps ..." just before it.
now() { date +%s.%N; }
deadline=$(( $(date +%s) + 120 ))
until grep -q "realtime, " "$out/logs/plant.log" 2>/dev/null; do
  kill -0 "${pid[plant]}" 2>/dev/null || { echo "fgnet: the plant exited before flying (see $out/logs/plant.log)" >&2; exit 1; }
  [ "$(date +%s)" -lt "$deadline" ] || { echo "fgnet: the plant did not start within 120 s (see $out/logs)" >&2; exit 1; }
  sleep 0.02
done
flight_start=$(now)
flight_time() { echo "$(now) $flight_start" | awk '{ printf "%.3f", $1 - $2 }'; }
printf 'event\tservice\tflight_time_s\n' > "$out/events.tsv"
if [ -n "$cut_service" ]; then
  sleep "$(echo "$cut_at $(flight_time)" | awk '{ d = $1 - $2; print (d > 0 ? d : 0) }')"
  ip -n "$hub" link set "v-$cut_service" down
  printf 'link down\t%s\t%s\n' "$cut_service" "$(flight_time)" >> "$out/events.tsv"
  echo "fgnet: $cut_service's link down at t = $(flight_time) s" >&2
  sleep "$cut_for"
  ip -n "$hub" link set "v-$cut_service" up
  printf 'link up\t%s\t%s\n' "$cut_service" "$(flight_time)" >> "$out/events.tsv"
  echo "fgnet: $cut_service's link up at t = $(flight_time) s" >&2
fi

# The plant stops by itself after the scenario's duration; then the rest, the recorder last.
plant_status=0
wait "${pid[plant]}" || plant_status=$?
pid[plant]=""
for s in mission governor nmpc perception recorder; do
  [ -n "${pid[$s]}" ] || continue
  kill -INT "${pid[$s]}" 2>/dev/null || true
  wait "${pid[$s]}" 2>/dev/null || true
  pid[$s]=""
done
[ "$plant_status" -eq 0 ] || { echo "fgnet: the plant exited with $plant_status (see $out/logs/plant.log)" >&2; exit 1; }
"$bin/fgctl" report "$out/record.fgrec" --out "$out" --no-figures --quiet > "$out/report.txt"
echo "fgnet: done; $out/summary.json, $out/trajectory.csv, $out/events.tsv" >&2
