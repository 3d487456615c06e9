#!/usr/bin/env bash
# The evidence (#15), from the code as it is: installs what it needs, builds, and writes
#   docs/experiments.md and docs/experiments/*.png — the reference's experiments (chapter 5,
#   Tables 4.1 and 4.3) explored on the simulated workcell, each figure beside the reference's
#   and the truth's, with pictures of each step; the checks in it are what tests/evidence/
#   asserts.
# Run as root on a fresh Debian machine (scripts/setup.sh installs the packages).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
commit=$(git rev-parse --short HEAD 2>/dev/null || echo "not a git checkout")
stamp="$(date -u +%F), $(nproc) cores ($cpu), commit $commit"
build/bin/evidence --docs docs --stamp "$stamp" --performance 5
echo "evidence: docs/experiments.md and docs/experiments/ written"
