#!/usr/bin/env bash
# Installs every Debian package that aex needs to build, test and benchmark.
# Idempotent: packages already present are not touched, and the package lists are
# refreshed only when something is missing. Run as root (or through sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config ccache git
  libeigen3-dev
  libopencv-dev
  libsqlite3-dev sqlite3
  libboost-dev
  nlohmann-json3-dev
  libsystemd-dev
  libqhull-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev
  libspdlog-dev
  clang-format
  gnuplot-nox
  systemd
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages are installed"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
