#!/usr/bin/env bash
# Configures and builds aex in ./build (Ninja, ccache, two jobs). With CI=true (or
# AEX_SANITIZERS=1) it first builds a second tree, ./build-asan, with AddressSanitizer and
# UndefinedBehaviorSanitizer (-O1, assertions on), whose whole test suite then runs as the test
# `sanitizers` of ./build; with CI=true warnings are errors. Extra arguments go to cmake's
# configure step of ./build. AEX_TARGETS="aexd aex aex_plugins" builds only those there.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
sanitizer_tree=
if [ "${CI:-}" = "true" ] || [ "${AEX_SANITIZERS:-}" = "1" ]; then
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAEX_WERROR="$werror" \
    -DAEX_SANITIZE=ON -DAEX_BUILD_BENCH=OFF >/dev/null
  cmake --build build-asan -j2
  sanitizer_tree="$(pwd)/build-asan"
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAEX_WERROR="$werror" \
  -DAEX_SANITIZER_TREE="$sanitizer_tree" "$@" >/dev/null
if [ -n "${AEX_TARGETS:-}" ]; then
  # shellcheck disable=SC2086
  cmake --build build -j2 --target ${AEX_TARGETS}
else
  cmake --build build -j2
fi
