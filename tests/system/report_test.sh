#!/usr/bin/env bash
# System test of scripts/report.py: runs `fgctl sim` (ERG+PSC, the quick controller) on the Fig. 3
# scenario, draws the report's figures from its output folder and checks them; then checks that a
# missing folder, a missing summary.json and a trajectory.csv without required columns exit 2 with a
# message naming what is missing, and that absent optional columns are no error.
# usage: report_test.sh FGCTL SOURCE_DIR     exit 77 (CTest skip) when matplotlib is unavailable
set -uo pipefail

fgctl=$1
root=$2
python=/usr/bin/python3
report="$root/scripts/report.py"
figures=(path states_inputs dsm timing decisions)

if ! "$python" -c "import matplotlib, numpy" 2>/dev/null; then
  echo "SKIP: $python cannot import matplotlib and numpy (apt-get install python3-matplotlib)"
  exit 77
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# Runs report.py on a folder that must be refused: exit code 2 and `expected` in the message.
expect_refused() {
  local folder=$1 expected=$2
  "$python" "$report" "$folder" --quiet >"$work/out" 2>"$work/err"
  local rc=$?
  [ "$rc" -eq 2 ] || fail "report.py $folder: exit code $rc, expected 2"
  grep -qF -- "$expected" "$work/err" || fail "report.py $folder: message lacks '$expected': $(cat "$work/err")"
}

run="$work/run"
"$fgctl" sim --quiet --scenario "$root/deploy/scenarios/paper_fig3.textproto" --controller erg-psc \
  --out "$run" >/dev/null
rc=$?
if [ "$rc" -ne 0 ] && [ "$rc" -ne 4 ]; then
  echo "FAIL: fgctl sim exited $rc"
  exit 1
fi

"$python" "$report" "$run" >"$work/listed" 2>"$work/progress" || fail "report.py $run exited $?: $(cat "$work/progress")"
for name in "${figures[@]}"; do
  for fmt in png svg; do
    file="$run/figures/$name.$fmt"
    [ -s "$file" ] || fail "$file missing or empty"
    grep -qxF "$file" "$work/listed" || fail "$file not listed on stdout"
  done
  [ "$(head -c 4 "$run/figures/$name.png" | tail -c 3)" = "PNG" ] || fail "$name.png is not a PNG"
  grep -q "<svg" "$run/figures/$name.svg" || fail "$name.svg is not an SVG"
done
[ -s "$work/progress" ] || fail "no progress on stderr without --quiet"

"$python" "$report" "$run" --quiet --formats png >/dev/null 2>"$work/err" || fail "report.py --quiet exited $?"
[ -s "$work/err" ] && fail "report.py --quiet wrote on stderr: $(cat "$work/err")"

required_only="$work/required_only"
mkdir "$required_only"
cp "$run/summary.json" "$required_only/"
cut -d, -f1-15 "$run/trajectory.csv" >"$required_only/trajectory.csv"
"$python" "$report" "$required_only" --quiet --formats png >/dev/null 2>"$work/err" \
  || fail "without optional columns: exit $?: $(cat "$work/err")"

expect_refused "$work/no_such_run" "no_such_run"

no_summary="$work/no_summary"
mkdir "$no_summary"
cp "$run/trajectory.csv" "$no_summary/"
expect_refused "$no_summary" "summary.json"

few_columns="$work/few_columns"
mkdir "$few_columns"
cp "$run/summary.json" "$few_columns/"
cut -d, -f1,2,4- "$run/trajectory.csv" >"$few_columns/trajectory.csv"  # without y
expect_refused "$few_columns" "required column(s): y"

if [ "$failures" -ne 0 ]; then
  echo "report_test: $failures failure(s)"
  exit 1
fi
echo "report_test: all checks passed"
