#!/usr/bin/env bash
# Builds the benchmarks (if needed) and runs them: sightline_bench (Harris) writes latest.json and
# prints a markdown table (bench/table.py) with the targets of bench/README.md checked;
# sightline_bench_{tracking,mapping,loop,scaling} write <part>.json (set HARRIS_ONLY=1 to skip
# them); bench/plot_scaling.py draws docs/figures/scaling.png from scaling.json.
#
# Results go to the build tree (<build dir>/bench-results/) or to --out DIR, never into the
# repository: bench/results/ holds the recorded runs bench/README.md quotes, and a new run is
# copied there by hand when it is meant to replace one (this script refuses --out bench/results).
#
# Usage: scripts/bench.sh [--out DIR] [extra sightline_bench arguments, e.g. --benchmark_filter=simd]
#   --out DIR             where the JSON goes (relative to the current folder; default
#                         <build dir>/bench-results, e.g. build/bench-results)
# Environment:
#   BUILD_DIR             build tree (default: build); configured here when it has no CMakeCache.txt
#   REPETITIONS           repetitions per benchmark, the table shows the median (default: 5)
#   JOBS                  parallel build jobs (default: nproc)
#   OPENCV_OPENCL_DEVICE  OpenCL device for both libraries (default: ":CPU:", PoCL)
# Take figures on a quiet machine: other load on the cores shows up as noise in every number.
set -euo pipefail
caller=$PWD  # --out is relative to where the script was called from
cd "$(dirname "$0")/.."
root=$PWD

build_dir=${BUILD_DIR:-build}
repetitions=${REPETITIONS:-5}
binary=$build_dir/bench/sightline_bench

out_dir=
bench_args=()
while (( $# )); do
  case $1 in
    --out) (( $# >= 2 )) || { echo "bench: --out needs a folder" >&2; exit 2; }; out_dir=$2; shift 2 ;;
    --out=*) out_dir=${1#*=}; shift ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) bench_args+=("$1"); shift ;;
  esac
done
if [[ -n $out_dir && $out_dir != /* ]]; then out_dir=$caller/$out_dir; fi
out_dir=${out_dir:-$build_dir/bench-results}
mkdir -p "$out_dir"
out_dir=$(cd "$out_dir" && pwd -P)
if [[ $out_dir == "$(cd "$root/bench/results" 2>/dev/null && pwd -P)" ]]; then
  echo "bench: not writing into bench/results/ (the recorded runs); use another --out and copy by hand" >&2
  exit 2
fi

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
mkdir -p "$POCL_CACHE_DIR" "$OPENCV_OPENCL_CACHE_DIR"

# The JSON appears under its final name only when the run completed.
tmp=$(mktemp "$out_dir/.latest.XXXXXX.json")
trap 'rm -f "$tmp"' EXIT
echo "bench: load average $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) CPUs" >&2
# Repetitions run in random order across benchmarks, so a burst of outside load spreads over many
# medians instead of ruining one benchmark.
"$binary" --benchmark_repetitions="$repetitions" --benchmark_enable_random_interleaving=true \
  --benchmark_out="$tmp" --benchmark_out_format=json ${bench_args[@]+"${bench_args[@]}"}
chmod 644 "$tmp"
mv "$tmp" "$out_dir/latest.json"
trap - EXIT

echo
/usr/bin/python3 "$root/bench/table.py" "$out_dir/latest.json"

if [[ -z ${HARRIS_ONLY:-} ]]; then
  for part in tracking mapping loop scaling; do
    out=$(mktemp "$out_dir/.$part.XXXXXX.json")
    trap 'rm -f "$out"' EXIT
    echo
    "$build_dir/bench/sightline_bench_$part" --benchmark_repetitions="$repetitions" \
      --benchmark_report_aggregates_only=true --benchmark_out="$out" --benchmark_out_format=json
    chmod 644 "$out"
    mv "$out" "$out_dir/$part.json"
    trap - EXIT
  done
fi
echo "bench: results in $out_dir" >&2
