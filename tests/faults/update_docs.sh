#!/bin/sh
# Copies the fault suite's table (written by fault_suite_test to <build>/tests/faults/fault_table.md) into
# docs/FAULTS.md, between the "fault-table" markers.
#   tests/faults/update_docs.sh BUILD_DIR
set -eu
if [ "$#" -ne 1 ]; then
  echo "usage: update_docs.sh BUILD_DIR" >&2
  exit 2
fi
root=$(cd "$(dirname "$0")/../.." && pwd)
table="$1/tests/faults/fault_table.md"
doc="$root/docs/FAULTS.md"
[ -f "$table" ] || { echo "update_docs.sh: no $table (run: ctest -L faults)" >&2; exit 1; }
awk -v table="$table" '
  /<!-- fault-table begin -->/ { print; while ((getline line < table) > 0) print line; skip = 1; next }
  /<!-- fault-table end -->/ { skip = 0 }
  !skip { print }
' "$doc" > "$doc.new"
mv "$doc.new" "$doc"
echo "docs/FAULTS.md: table from $table"
