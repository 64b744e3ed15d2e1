#!/usr/bin/env bash
# Installs the build into a scratch prefix, builds a consumer with find_package(sightline), runs it,
# runs the installed CLI, and imports the installed Python module.
# Usage: check.sh <build dir> <scratch dir> <python>
set -euo pipefail
build=$1 scratch=$2 python=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$scratch" && mkdir -p "$scratch"
cmake --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
cmake -S "$here" -B "$scratch/consumer" -DCMAKE_PREFIX_PATH="$scratch/prefix" -DCMAKE_BUILD_TYPE=Release > "$scratch/configure.log"
cmake --build "$scratch/consumer" > "$scratch/build.log"
"$scratch/consumer/consumer"
"$scratch/prefix/bin/sightline" harris --repeat 1 --backends scalar -o "$scratch/heat.png" > /dev/null
test -s "$scratch/heat.png"
if [[ -n "$python" ]]; then
  site=$(find "$scratch/prefix" -type d -name sightline -path '*packages*' | head -1)
  [[ -n "$site" ]] || { echo "the Python package was not installed"; exit 1; }
  (cd "$scratch" && PYTHONPATH=$(dirname "$site") "$python" -c \
    "import sightline, numpy as np; r = sightline.harris(np.zeros((8, 8), np.uint8), backend='scalar'); assert r.shape == (8, 8); print('python', sightline.__file__)")
fi
echo "install check passed"
