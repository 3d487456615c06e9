#!/usr/bin/env bash
# systemd-analyze verify on deploy/aexd.service, with ExecStart pointing at the aexd just built
# (the unit names the installed one). Usage: verify_unit.sh SOURCE_DIR AEXD
set -euo pipefail
source_dir="$1"
aexd="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
sed "s|/usr/local/bin/aexd|$aexd|" "$source_dir/deploy/aexd.service" > "$dir/aexd.service"
systemd-analyze verify "$dir/aexd.service"
echo "deploy/aexd.service: systemd-analyze verify passes"
