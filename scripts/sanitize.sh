#!/usr/bin/env bash
# The C++ tests again, built by clang with AddressSanitizer and UndefinedBehaviorSanitizer
# (float-cast-overflow included, every report fatal: -fno-sanitize-recover=all), in build-sanitize/;
# the same build carries the libFuzzer harnesses that scripts/fuzz.sh runs.
# The Python module, the benchmarks and the install check are left out: they would test the
# interpreter's and the toolchain's memory, not ours. The CLI's end-to-end scripts (cli, fly: the
# same flights on three backends and reruns) would take most of CI's time under ASan; one short
# flight of the loop runs instead. .ci/run runs this after the main tests.
#
# Usage: scripts/sanitize.sh [extra ctest arguments, e.g. -R Hardening]
# Environment: BUILD_DIR (default build-sanitize), JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build_dir=${BUILD_DIR:-build-sanitize}
jobs=${JOBS:-$(nproc)}

if ! command -v clang++ >/dev/null; then
  echo "sanitize: clang++ is missing (apt-get install clang libclang-rt-14-dev, or run scripts/setup.sh)" >&2
  exit 2
fi
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSIGHTLINE_SANITIZE=ON -DSIGHTLINE_FUZZ=ON -DSIGHTLINE_PYTHON=OFF -DSIGHTLINE_BENCH=OFF "${launcher[@]}" >/dev/null
cmake --build "$build_dir" -j "$jobs"

# Leaks inside the OpenCL runtime (PoCL's and the ICD loader's process-lifetime allocations) are
# not ours; everything else is reported.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Reports name their source lines when a symbolizer is found (Debian puts it under /usr/lib/llvm-N).
for s in /usr/lib/llvm-*/bin/llvm-symbolizer; do [[ -x $s ]] && export ASAN_SYMBOLIZER_PATH=$s; done
# The full-HD Harris comparisons repeat, per SIMD target, what the random sizes already cover for
# memory errors, at a tenth of CI's sanitizer time: left to the main run. The end-to-end CLI scripts
# are left to it too: `replay`'s bad-video cases make OpenCV probe its GStreamer and camera (libusb)
# backends, whose plugins leak and are unloaded before LeakSanitizer can name them; the replay
# readers' own C++ tests (sightline_replay_tests) run here.
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -E '^(python|python_campaign|install|bench_loop|cli|fly|replay)$|EqualsReferenceAtFullHd' "$@"

# The closed loop under the sanitizers: the short scenario's first 12 simulated seconds (the
# approach and the start of the avoidance) on the SIMD backend.
flight=$build_dir/sanitize-flight
rm -rf "$flight"
"$build_dir/bindings/cli/sightline" fly scenarios/paper_short.yaml --out "$flight" --set duration_s=12 \
  --backend simd --quiet --no-figures --no-video
echo "sanitize: the short flight ran clean"
