#!/usr/bin/env bash
# Installs every Debian bookworm package biomorph needs, then configures and builds it in ./build.
# Run from anywhere, as root or with sudo available. Extra arguments go to the cmake configure step.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libmujoco-dev libmujoco-samples      # MuJoCo 2.2.2 and its mujoco-record sample (render benchmark)
  libeigen3-dev                        # fixed-size linear algebra
  libosmesa6-dev                       # headless offscreen OpenGL
  ffmpeg                               # H.264 encoding, ffprobe in the tests
  libpng-dev                           # PNG snapshots
  libcli11-dev nlohmann-json3-dev      # command-line parsing, machine-readable output
  libgtest-dev googletest libbenchmark-dev
  python3 python3-matplotlib           # plots from the simulation log
)

sudo=""
if [ "$(id -u)" != 0 ]; then sudo="sudo"; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j"$(nproc)"
