#!/usr/bin/env bash
# The main job: aexd serves the simulated workcell of a scene (the reference's experiment 6 by
# default), a whole exploration is driven through aex, each object's features are printed as a
# table, and the report, the models' pictures and meshes are written to demo-output/ (or
# $AEX_DEMO_DIR), with the programs of build/ (or $AEX_BUILD_DIR). Usage: scripts/demo.sh [SCENE]
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-scenes/experiment-6.json}"
out="${AEX_DEMO_DIR:-demo-output}"
state="$out/state"
bin="${AEX_BUILD_DIR:-build}/bin"
rm -rf "$out"
mkdir -p "$out"

"$bin/aexd" serve --listen 127.0.0.1:0 --state-dir "$state" --scene "$scene" 2>"$out/aexd.log" &
pid=$!
trap 'kill -TERM $pid 2>/dev/null || true; wait $pid 2>/dev/null || true' EXIT
port=
for _ in $(seq 200); do
  port="$(grep -o 'listening on 127\.0\.0\.1:[0-9]*' "$out/aexd.log" | grep -o '[0-9]*$' || true)"
  [ -n "$port" ] && break
  if ! kill -0 "$pid" 2>/dev/null; then
    echo "demo: aexd did not start:" >&2
    cat "$out/aexd.log" >&2
    exit 1
  fi
  sleep 0.1
done
[ -n "$port" ] || { echo "demo: aexd did not start listening" >&2; exit 1; }
aex() { "$bin/aex" --connect "127.0.0.1:$port" --token-file "$state/token" "$@"; }

echo "aexd serves $scene on 127.0.0.1:$port (state in $state)"
aex run --why "the main job" >/dev/null
until aex status | grep -q '^stopped:'; do sleep 0.2; done
aex status | grep '^stopped:'
echo
aex objects
echo
aex report >"$out/report.json"
for id in $(aex objects | awk 'NR > 1 && $4 != "-" { print $1 }'); do
  aex model "$id" --format obj -o "$out/object-$id.obj" 2>/dev/null
  aex model "$id" --format stl -o "$out/object-$id.stl" 2>/dev/null
  aex picture "$id" -o "$out/object-$id.png" 2>/dev/null
done
echo "the report: $out/report.json; the models' pictures and meshes: $out/object-*.png, .obj, .stl;"
echo "the blackboard: $state/sessions/1.sqlite (sqlite3 -readonly; docs/schema.md); the log: $out/aexd.log"
