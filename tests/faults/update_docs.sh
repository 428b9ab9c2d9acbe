#!/bin/sh
# Copies the fault suite's table (written by fault_suite_test to <build>/tests/faults/fault_table.md)
# into docs/FAULTS.md between the "fault-table" markers, and its rows other than the per-kind fault
# counts, the largest gap's trial (its flags) and the per-CPU wake-up probes into README.md between
# the "fault-summary" markers.
#   tests/faults/update_docs.sh BUILD_DIR
set -eu
if [ "$#" -ne 1 ]; then
  echo "usage: update_docs.sh BUILD_DIR" >&2
  exit 2
fi
root=$(cd "$(dirname "$0")/../.." && pwd)
table="$1/tests/faults/fault_table.md"
[ -f "$table" ] || { echo "update_docs.sh: no $table (run: ctest -L faults)" >&2; exit 1; }
summary=$(mktemp)
trap 'rm -f "$summary"' EXIT
{
  echo "The last fault suite (\`ctest -L faults\`; every fault kind and count in docs/FAULTS.md):"
  echo
  grep -v -e '^| faults: ' -e '^| the largest gap: when' -e '^| the machine during' "$table"
} > "$summary"
# between DOC BEGIN-MARKER END-MARKER FILE: replaces what lies between the two marker lines.
between() {
  awk -v body="$4" -v begin="$2" -v end="$3" '
    index($0, begin) { print; while ((getline line < body) > 0) print line; skip = 1; next }
    index($0, end) { skip = 0 }
    !skip { print }
  ' "$1" > "$1.new"
  mv "$1.new" "$1"
}
between "$root/docs/FAULTS.md" "<!-- fault-table begin -->" "<!-- fault-table end -->" "$table"
between "$root/README.md" "<!-- fault-summary begin -->" "<!-- fault-summary end -->" "$summary"
echo "docs/FAULTS.md and README.md: table from $table"
