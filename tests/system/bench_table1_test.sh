#!/usr/bin/env bash
# System test of `fgctl bench table1`: the usage and its errors, then a short run
# (N = 5, 10, 4 s of the Fig. 3 scenario, one repeat) whose table files must exist with the expected
# columns, one row per scheme, zero violations, and a page with its Table I section. Times are only
# printed, never checked.
# usage: bench_table1_test.sh FGCTL SOURCE_DIR
set -uo pipefail

fgctl=$1
root=$2
scenario="$root/deploy/scenarios/paper_fig3.textproto"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# Runs fgctl with the given arguments and expects exit code `want`.
expect_exit() {
  local want=$1
  shift
  "$fgctl" "$@" >"$work/out" 2>"$work/err"
  local rc=$?
  [ "$rc" -eq "$want" ] || fail "fgctl $*: exit code $rc, expected $want; stderr: $(cat "$work/err")"
}

expect_exit 0 bench --help
grep -q "table1" "$work/out" || fail "fgctl bench --help does not list table1"
expect_exit 0 bench table1 --help
for option in --horizons --duration --repeats --out --results --json --quiet; do
  grep -qF -- "$option" "$work/out" || fail "fgctl bench table1 --help lacks $option"
done
expect_exit 2 bench
expect_exit 2 bench table2
expect_exit 2 bench table1 --no-such-flag
grep -qF -- "--no-such-flag" "$work/err" || fail "the bad flag is not named: $(cat "$work/err")"
expect_exit 2 bench table1 --horizons 5,x
expect_exit 2 bench table1 --horizons 5,5
expect_exit 2 bench table1 --repeats 0
expect_exit 2 bench table1 --duration -1
expect_exit 3 bench table1 --scenario "$work/missing.textproto"

out="$work/table1"
expect_exit 0 bench table1 --scenario "$scenario" --horizons 5,10 --duration 4 --repeats 1 --quiet \
  --out "$out" --results "$work/RESULTS.md"
cat "$work/out"
for file in table1.md table1.csv summary-erg-psc.json summary-fg-nmpc-5.json summary-fg-nmpc-10.json; do
  [ -s "$out/$file" ] || fail "$out/$file is missing or empty"
done

csv="$out/table1.csv"
header=$(head -n 1 "$csv")
for column in scheme controller horizon t_ave_total_ms t_max_total_ms t_ave_controller_ms t_max_controller_ms \
  t_ave_governor_ms t_max_governor_ms p50_total_ms p99_total_ms sqp_iterations_mean sqp_iterations_max \
  fallback_steps violations j_cum_cl j_cum_cl_target gain_margin_pct gain_margin_target_pct targets_reached \
  reach_time_s_1 peak_rss_mb paper_t_ave_total_ms paper_gain_margin_pct; do
  echo ",$header," | grep -qF ",$column," || fail "table1.csv lacks the column $column: $header"
done
rows=$(($(wc -l <"$csv") - 1))
[ "$rows" -eq 3 ] || fail "table1.csv has $rows rows, expected 3 (ERG & PSC, N = 5, N = 10)"
# The scheme names contain commas inside quotes: read the file with a CSV parser.
/usr/bin/python3 - "$csv" <<'PY' || fail "table1.csv: nonzero violations or a malformed row"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
bad = [r["scheme"] for r in rows if r["violations"] != "0"]
if bad:
    sys.exit(f"violations in {bad}")
margin = {r["horizon"]: r["gain_margin_pct"] for r in rows if r["controller"] == "fg-nmpc"}
if float(margin["10"]) != 0.0:
    sys.exit(f"the reference column (N = 10, the longest run) must have a 0 % margin, got {margin['10']}")
PY

grep -qF "ERG & PSC (M = 100)" "$out/table1.md" || fail "table1.md lacks the ERG & PSC column"
grep -qF "FG & NMPC (N = 10, M = 110)" "$out/table1.md" || fail "table1.md lacks the N = 10 column"
grep -qF "Speed goals" "$out/table1.md" || fail "table1.md lacks the speed goals"
grep -qF "<!-- bench:table1 -->" "$work/RESULTS.md" || fail "RESULTS.md lacks the table1 section"
grep -qF "<!-- bench:fig4 -->" "$work/RESULTS.md" || fail "RESULTS.md lacks the fig4 placeholder"
# Regenerating replaces the section rather than adding a second one.
expect_exit 0 bench table1 --scenario "$scenario" --horizons 5 --duration 1 --repeats 1 --quiet \
  --out "$work/again" --results "$work/RESULTS.md"
count=$(grep -cF "<!-- bench:table1 -->" "$work/RESULTS.md")
[ "$count" -eq 1 ] || fail "RESULTS.md has $count table1 sections after regenerating, expected 1"

expect_exit 0 bench table1 --scenario "$scenario" --horizons 5 --duration 1 --repeats 1 --quiet --json --out "$work/json"
/usr/bin/python3 -c "import json,sys; rows=json.load(open(sys.argv[1])); assert len(rows) == 2, rows" "$work/out" \
  || fail "--json does not print two rows: $(cat "$work/out")"

if [ "$failures" -eq 0 ]; then
  echo "PASS"
  exit 0
fi
exit 1
