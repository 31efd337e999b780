#!/usr/bin/env bash
# Sets biomorph up on a fresh Debian bookworm machine and builds it in ./build:
#  1. the Debian packages (compiler, Eigen, OSMesa, ffmpeg, CLI11, nlohmann-json, libpng,
#     GoogleTest, Google Benchmark, python3-venv and -dev, Xvfb for the viewer test);
#  2. the project's virtual environment .venv with requirements.txt from the Python Package Index
#     (MuJoCo: its wheel carries the C headers and libmujoco.so; matplotlib for the plots;
#     pybind11, scikit-build-core and pytest for the Python package);
#  3. cmake configure + build (CMake finds MuJoCo and pybind11 through .venv/bin/python);
#  4. the build's Python package (build/python/biomorph) on .venv's path, as an editable install
#     would put it: .venv/bin/python can `import biomorph`.
# Run from anywhere, as root or with sudo available. Extra arguments go to the cmake configure step.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libeigen3-dev                        # fixed-size linear algebra
  libosmesa6-dev                       # headless offscreen OpenGL
  ffmpeg                               # H.264 encoding, ffprobe in the tests
  libpng-dev                           # PNG snapshots
  libcli11-dev nlohmann-json3-dev      # command-line parsing, machine-readable output
  libgtest-dev googletest libbenchmark-dev
  python3 python3-venv python3-dev     # the project's virtual environment, the Python package
  xvfb                                 # a virtual X display for the viewer test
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

# Debian's own Python (not a pyenv or conda one on PATH), so the environment is the same everywhere.
if [ ! -x .venv/bin/python ]; then /usr/bin/python3 -m venv .venv; fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBIOMORPH_PYTHON="$PWD/.venv/bin/python" "$@"
cmake --build build -j"$(nproc)"

site_packages=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_path("purelib"))')
echo "$PWD/build/python" > "$site_packages/biomorph-build.pth"
