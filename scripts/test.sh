#!/usr/bin/env bash
# Installs the dependencies, builds, and runs every test (C++ through CTest, which also runs pytest).
# Usage: scripts/test.sh [--no-install] [extra cmake -D options...]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh "$@"
ctest --test-dir build --output-on-failure -j "$(nproc)"
