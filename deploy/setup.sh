#!/usr/bin/env bash
# Installs every Debian package roundup needs and builds it (Release) into
# build/. Safe to run again: apt skips what is installed, cmake rebuilds
# only what changed.
#   deploy/setup.sh            install + build
#   deploy/setup.sh --no-apt   build only
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"

packages=(
  build-essential cmake
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  librsvg2-bin python3
  clang-14 libclang-rt-14-dev clang-format
  cyclonedds-dev cyclonedds-tools iproute2 nftables
)

if [[ "${1:-}" != "--no-apt" ]]; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "setup: installing ${missing[*]}"
    sudo_cmd=()
    [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
  else
    echo "setup: every Debian package is installed"
  fi
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
echo "setup: built into build/bin: $(ls build/bin | tr '\n' ' ')"
