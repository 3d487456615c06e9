#!/usr/bin/env bash
# Fails (and lists the files) when a tracked C++ file is not formatted as .clang-format says.
# Usage: scripts/check-format.sh [clang-format]; scripts/format.sh formats them.
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format="${1:-clang-format}"
mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cc' '*.h')
bad=()
for f in "${files[@]}"; do
  if ! "$clang_format" --dry-run --Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "not formatted as .clang-format says (run scripts/format.sh):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "all ${#files[@]} files formatted"
