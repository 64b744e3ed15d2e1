#!/usr/bin/env bash
# Installs Sightline's Debian 12 dependencies (idempotent) and builds into build/.
# Usage: scripts/setup.sh [--no-install] [extra cmake -D options...]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libopencv-dev libeigen3-dev libembree-dev libtbb-dev libhwy-dev
  pybind11-dev python3-dev python3-numpy python3-opencv python3-pytest python3-scipy python3-matplotlib python3-yaml
  python3-skimage  # photographs (tests/python/test_tracking.py: astronaut, camera, coffee, brick, grass, gravel...)
  python3-hypothesis
  python3-distributed  # sightline campaign: Monte-Carlo flights on Dask (LocalCluster or a scheduler)
  pocl-opencl-icd ocl-icd-opencl-dev clinfo
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev
  libtinyobjloader-dev libyaml-cpp-dev
  clang libclang-rt-14-dev llvm-14  # scripts/sanitize.sh and scripts/fuzz.sh: ASan, UBSan, libFuzzer
  clang-format clang-tidy  # scripts/lint.sh: the house style (.clang-format) and the .clang-tidy checks
)

install=1
if [[ "${1:-}" == "--no-install" ]]; then install=0; shift; fi

if (( install )); then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if (( ${#missing[@]} )); then
    echo "setup: installing ${missing[*]}"
    sudo_cmd=()
    (( EUID == 0 )) || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -q
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
fi

jobs=$(nproc)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 "$@"
cmake --build build -j "$jobs"
