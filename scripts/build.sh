#!/usr/bin/env bash
# Configures and builds aex in ./build (Ninja, ccache, two jobs). With CI=true warnings are
# errors. Extra arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAEX_WERROR="$werror" "$@" >/dev/null
cmake --build build -j2
