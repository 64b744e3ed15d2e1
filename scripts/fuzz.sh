#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (clang, ASan + UBSan, in the sanitizer build) and runs
# each: first on its kept regression inputs (tests/fuzz/regressions/<harness>/, every crash ever
# found), then fuzzing for a bounded time from the seed corpus (tests/fuzz/corpus/<harness>/).
# A crash fails the run; its input is copied into regressions/ so it is kept and rerun from then on.
#
# Usage: scripts/fuzz.sh [--seconds N] [harness ...]   (default 30 s each, every harness)
# Environment: BUILD_DIR (default build-sanitize, shared with scripts/sanitize.sh), JOBS.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=30
harnesses=()
while (( $# )); do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --seconds=*) seconds=${1#*=}; shift ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) harnesses+=("$1"); shift ;;
  esac
done
(( ${#harnesses[@]} )) || harnesses=(mesh_fuzz heightmap_fuzz scenario_fuzz kernels_fuzz)
[[ $seconds =~ ^[0-9]+$ ]] || { echo "fuzz: --seconds needs a whole number, got '$seconds'" >&2; exit 2; }

build_dir=${BUILD_DIR:-build-sanitize}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSIGHTLINE_SANITIZE=ON -DSIGHTLINE_FUZZ=ON -DSIGHTLINE_PYTHON=OFF -DSIGHTLINE_BENCH=OFF "${launcher[@]}" >/dev/null
cmake --build "$build_dir" --target "${harnesses[@]}" -j "${JOBS:-$(nproc)}"

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Reports name their source lines when a symbolizer is found (Debian puts it under /usr/lib/llvm-N).
for s in /usr/lib/llvm-*/bin/llvm-symbolizer; do [[ -x $s ]] && export ASAN_SYMBOLIZER_PATH=$s; done
export OPENCV_LOG_LEVEL=ERROR
failed=0
for h in "${harnesses[@]}"; do
  binary=$build_dir/tests/fuzz/$h
  seeds=$root/tests/fuzz/corpus/$h
  kept=$root/tests/fuzz/regressions/$h
  work=$build_dir/fuzz/$h
  artifacts=$build_dir/fuzz/$h-crashes
  mkdir -p "$work" "$artifacts" "$kept"
  if compgen -G "$kept/*" >/dev/null; then
    echo "fuzz: $h: rerunning $(ls "$kept" | wc -l) kept inputs"
    "$binary" "$kept"/* >"$build_dir/fuzz/$h-regressions.log" 2>&1 || {
      echo "fuzz: $h fails on a kept regression input:" >&2
      tail -30 "$build_dir/fuzz/$h-regressions.log" >&2
      failed=1
      continue
    }
  fi
  echo "fuzz: $h: ${seconds} s from $(ls "$seeds" 2>/dev/null | wc -l) seeds"
  # New inputs go to the scratch corpus; the seeds in the repository are read, never rewritten.
  if ! "$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -artifact_prefix="$artifacts/" -print_final_stats=1 "$work" "$seeds" >"$build_dir/fuzz/$h.log" 2>&1; then
    echo "fuzz: $h found a failure:" >&2
    grep -E "==[0-9]+==ERROR|SUMMARY|Test unit written|deadly signal|ALARM|out-of-memory" "$build_dir/fuzz/$h.log" | head -20 >&2 || tail -30 "$build_dir/fuzz/$h.log" >&2
    for crash in "$artifacts"/*; do
      [[ -f $crash ]] && cp "$crash" "$kept/" && echo "fuzz: kept $kept/$(basename "$crash")" >&2
    done
    failed=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build_dir/fuzz/$h.log" | tr '\n' ' '
    echo
  fi
done
exit $failed
