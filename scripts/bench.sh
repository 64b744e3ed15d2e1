#!/usr/bin/env bash
# Builds the benchmarks (if needed) and runs them: sightline_bench (Harris) keeps its JSON in
# bench/results/latest.json and prints a markdown table (bench/table.py) with the targets of
# bench/README.md checked; sightline_bench_{tracking,mapping,loop,scaling} write
# bench/results/<part>.json (set HARRIS_ONLY=1 to skip them); bench/plot_scaling.py draws
# docs/figures/scaling.png from scaling.json.
#
# Usage: scripts/bench.sh [extra sightline_bench arguments, e.g. --benchmark_filter=simd]
# Environment:
#   BUILD_DIR             build tree (default: build); configured here when it has no CMakeCache.txt
#   REPETITIONS           repetitions per benchmark, the table shows the median (default: 5)
#   JOBS                  parallel build jobs (default: nproc)
#   OPENCV_OPENCL_DEVICE  OpenCL device for both libraries (default: ":CPU:", PoCL)
# Take figures on a quiet machine: other load on the cores shows up as noise in every number.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

build_dir=${BUILD_DIR:-build}
repetitions=${REPETITIONS:-5}
binary=$build_dir/bench/sightline_bench

if [[ ! -f $build_dir/CMakeCache.txt ]] || grep -q '^SIGHTLINE_BENCH:BOOL=OFF' "$build_dir/CMakeCache.txt"; then
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 \
    -DSIGHTLINE_BENCH=ON
fi
cmake --build "$build_dir" --target sightline_bench sightline_bench_tracking sightline_bench_mapping sightline_bench_loop sightline_bench_scaling \
  -j "${JOBS:-$(nproc)}"

build_abs=$(cd "$build_dir" && pwd)
export OPENCV_OPENCL_DEVICE=${OPENCV_OPENCL_DEVICE-:CPU:}
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$build_abs/cache/pocl}
export OPENCV_OPENCL_CACHE_DIR=${OPENCV_OPENCL_CACHE_DIR:-$build_abs/cache/opencv}
mkdir -p "$POCL_CACHE_DIR" "$OPENCV_OPENCL_CACHE_DIR" "$root/bench/results"

# The JSON appears under its final name only when the run completed.
tmp=$(mktemp "$root/bench/results/.latest.XXXXXX.json")
trap 'rm -f "$tmp"' EXIT
echo "bench: load average $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) CPUs" >&2
# Repetitions run in random order across benchmarks, so a burst of outside load spreads over many
# medians instead of ruining one benchmark.
"$binary" --benchmark_repetitions="$repetitions" --benchmark_enable_random_interleaving=true \
  --benchmark_out="$tmp" --benchmark_out_format=json "$@"
chmod 644 "$tmp"
mv "$tmp" "$root/bench/results/latest.json"
trap - EXIT

echo
/usr/bin/python3 "$root/bench/table.py" "$root/bench/results/latest.json"

if [[ -z ${HARRIS_ONLY:-} ]]; then
  for part in tracking mapping loop scaling; do
    out=$(mktemp "$root/bench/results/.$part.XXXXXX.json")
    trap 'rm -f "$out"' EXIT
    echo
    "$build_dir/bench/sightline_bench_$part" --benchmark_repetitions="$repetitions" \
      --benchmark_report_aggregates_only=true --benchmark_out="$out" --benchmark_out_format=json
    chmod 644 "$out"
    mv "$out" "$root/bench/results/$part.json"
    trap - EXIT
  done
fi
