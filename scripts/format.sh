#!/usr/bin/env bash
# Formats every C++ source of the tree with clang-format and .clang-format, in place; with --check,
# changes nothing and exits 1 naming each file that is not formatted (the test `source_format`).
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
case "${1:-}" in
  --check) check=1 ;;
  "") ;;
  -h|--help) sed -n '2,3p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "format.sh: unknown argument '$1' (known: --check)" >&2; exit 2 ;;
esac
if ! command -v clang-format >/dev/null; then
  echo "format.sh: clang-format is not installed (bash scripts/setup.sh installs it)" >&2
  exit 2
fi
if [ -d .git ]; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cc' '*.h')
else
  mapfile -t files < <(find common services tests bench -name '*.cc' -o -name '*.h' | sort)
fi
if [ "$check" = 0 ]; then
  clang-format -i "${files[@]}"
  echo "format.sh: ${#files[@]} files formatted" >&2
  exit 0
fi
unformatted=()
for f in "${files[@]}"; do
  if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then unformatted+=("$f"); fi
done
if [ "${#unformatted[@]}" -gt 0 ]; then
  printf 'format.sh: not formatted (bash scripts/format.sh formats them): %s\n' "${unformatted[@]}" >&2
  exit 1
fi
echo "format.sh: all ${#files[@]} files formatted" >&2
