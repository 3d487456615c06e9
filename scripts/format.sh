#!/usr/bin/env bash
# Formats every tracked C++ file as .clang-format says.
set -euo pipefail
cd "$(dirname "$0")/.."
git ls-files --cached --others --exclude-standard '*.cc' '*.h' | xargs "${1:-clang-format}" -i
