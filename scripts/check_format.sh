#!/usr/bin/env bash
# Checks the C++ sources against .clang-format with clang-format-14 (Debian 12: apt-get install
# clang-format-14): lists every file it would change, with the number of lines that would change,
# and exits 1 if there is any. Nothing is modified unless --fix is given (then the files are
# reformatted in place). CLANG_FORMAT names another binary.
#
#   bash scripts/check_format.sh            # check
#   bash scripts/check_format.sh --fix      # reformat
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format-14}
command -v "$clang_format" >/dev/null || { echo "check_format: $clang_format not found (apt-get install clang-format-14)"; exit 2; }
mapfile -t files < <(git ls-files --cached --others --exclude-standard -- src include tools tests bench fuzz python examples |
                     grep -E '\.(c|cc|cpp|cxx|h|hh|hpp)$' | sort -u)
if [ "${1:-}" = "--fix" ]; then
  "$clang_format" -i --style=file "${files[@]}"
  echo "check_format: formatted ${#files[@]} files"
  exit 0
fi
# One clang-format process for the list (--dry-run warns once per replacement); then the lines
# each flagged file would change, from a diff of it with its formatted text.
mapfile -t flagged < <("$clang_format" --dry-run --style=file "${files[@]}" 2>&1 |
                       sed -n 's/^\(.*\):[0-9]*:[0-9]*: warning: code should be clang-formatted.*/\1/p' | sort -u)
total=0
for file in "${flagged[@]}"; do
  lines=$("$clang_format" --style=file "$file" | diff "$file" - | grep -c '^<' || true)
  echo "$file: $lines lines"
  total=$((total + lines))
done
if [ "${#flagged[@]}" -gt 0 ]; then
  echo "check_format: ${#flagged[@]} of ${#files[@]} files differ from .clang-format ($total lines); bash scripts/check_format.sh --fix"
  exit 1
fi
echo "check_format: ${#files[@]} files follow .clang-format"
