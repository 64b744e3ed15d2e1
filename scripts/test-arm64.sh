#!/usr/bin/env bash
# The kernels on 64-bit ARM: cross-builds the kernel layer and its bit-exactness tests
# (SIGHTLINE_KERNELS_ONLY) with Debian's g++-aarch64-linux-gnu into build-arm64/, checks that no
# fused multiply-add reached the kernels (-ffp-contract=off: GCC fuses by default on AArch64), and
# runs the tests under qemu-user on emulated CPUs that together offer every ARM target Highway 1.0.3
# compiles: NEON, SVE and SVE2 at 128, 256, 512 and 2048-bit vectors, SVE_256, SVE2_128, and the
# scalar fallback. On each CPU the supported targets must be exactly the expected ones and each must
# really run (tests/kernels/targets_test.cpp), so none silently falls back to another.
#
# Packages. The cross compiler and qemu-user come from Debian (installed when missing, as root or
# through sudo, like scripts/setup.sh). Highway and GoogleTest for arm64 are Debian's own arm64
# builds (libhwy1, libhwy-dev, libgtest-dev, the very versions installed for amd64), downloaded with
# apt-get and unpacked with dpkg -x into build-arm64/sysroot, not installed: installing them through
# multiarch (dpkg --add-architecture arm64) would register a foreign architecture on the machine and
# pull libc6:arm64, libstdc++6:arm64 and libgcc-s1:arm64, which as Multi-Arch: same packages must be
# exactly the amd64 versions (a fresh image lagging the mirror has its amd64 libc upgraded too).
# The unpacked libraries need nothing but the cross toolchain's runtime in /usr/aarch64-linux-gnu.
# Highway cannot be compiled from libhwy-dev alone: its run-time dispatch (targets.cc) ships only in
# the library.
#
# Usage: scripts/test-arm64.sh [--no-install] [extra gtest arguments, e.g. --gtest_filter=*Harris*]
# Environment: SIGHTLINE_TEST_SEED (default: drawn and printed; the same seed on every CPU, and
# `SIGHTLINE_TEST_SEED=<seed> build/tests/kernels/sightline_kernel_tests` repeats the cases on x86),
# SIGHTLINE_KERNEL_TEST_SCALE (percent of the x86 case counts, default 100), BUILD_DIR (default
# build-arm64), JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build_dir=${BUILD_DIR:-build-arm64}
jobs=${JOBS:-$(nproc)}
start=$(date +%s)

install=1
if [[ "${1:-}" == "--no-install" ]]; then install=0; shift; fi

sudo_cmd=()
(( EUID == 0 )) || sudo_cmd=(sudo)
as_root() { "${sudo_cmd[@]}" "$@"; }

# --- Host packages -----------------------------------------------------------------------------
packages=(cmake g++-aarch64-linux-gnu qemu-user libhwy-dev libgtest-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if (( ${#missing[@]} )); then
  if (( !install )); then echo "test-arm64: missing packages: ${missing[*]}" >&2; exit 2; fi
  echo "test-arm64: installing ${missing[*]}"
  as_root apt-get update -q
  DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# --- arm64 Highway and GoogleTest, unpacked ----------------------------------------------------
# The same versions as the amd64 packages, so the headers the x86 build uses are these.
hwy_version=$(dpkg-query -W -f='${Version}' libhwy-dev)
gtest_version=$(dpkg-query -W -f='${Version}' libgtest-dev)
arm_debs=("libhwy1:arm64=$hwy_version" "libhwy-dev:arm64=$hwy_version" "libgtest-dev:arm64=$gtest_version")
sysroot=$root/$build_dir/sysroot
stamp="$sysroot/.packages"
if [[ ! -f "$stamp" || "$(cat "$stamp")" != "${arm_debs[*]}" ]]; then
  debs=$root/$build_dir/debs
  rm -rf "$sysroot" "$debs" && mkdir -p "$sysroot" "$debs"
  # apt reads arm64 package lists only when asked for that architecture; this adds them to apt's
  # lists without registering arm64 with dpkg.
  apt_arm=(-q -o APT::Architectures::=amd64 -o APT::Architectures::=arm64 -o APT::Sandbox::User=root)
  if ! (cd "$debs" && apt-get "${apt_arm[@]}" download "${arm_debs[@]}" >/dev/null 2>&1); then
    if (( !install )); then echo "test-arm64: arm64 package lists missing (run without --no-install)" >&2; exit 2; fi
    as_root apt-get "${apt_arm[@]}" update >/dev/null
    (cd "$debs" && apt-get "${apt_arm[@]}" download "${arm_debs[@]}")
  fi
  for deb in "$debs"/*.deb; do dpkg -x "$deb" "$sysroot"; done
  echo "${arm_debs[*]}" > "$stamp"
fi

# --- Cross build -------------------------------------------------------------------------------
cmake -S . -B "$build_dir" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/aarch64-linux-gnu.cmake" \
  -DSIGHTLINE_KERNELS_ONLY=ON -DSIGHTLINE_ARM64_SYSROOT="$sysroot" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$jobs"
tests=$root/$build_dir/tests/kernels/sightline_kernel_tests
built=$(date +%s)

# -ffp-contract=off holds on ARM: not one fused multiply-add (scalar, NEON or SVE form) in the
# kernels' code. Without the flag GCC emits them in fallback/harris.cpp and every SIMD Harris target.
fused='\s(fmadd|fmsub|fnmadd|fnmsub|fmla|fmls|fmad|fmsb|fnmla|fnmls|fnmad|fnmsb)\s'
for o in "$build_dir"/fallback/CMakeFiles/sightline_fallback.dir/*.o "$build_dir"/kernels/CMakeFiles/sightline_simd.dir/simd/*.o; do
  # grep -c reads everything: grep -q would stop early and objdump's SIGPIPE fail the pipeline.
  count=$(aarch64-linux-gnu-objdump -d "$o" | grep -cE "$fused" || true)
  if (( count > 0 )); then
    echo "test-arm64: $count fused multiply-adds in $o (is -ffp-contract=off lost, or MulAdd used?):" >&2
    aarch64-linux-gnu-objdump -d "$o" | grep -E "$fused" | head -5 >&2 || true
    exit 1
  fi
done

# --- Runs under qemu ---------------------------------------------------------------------------
seed=${SIGHTLINE_TEST_SEED:-$(od -An -N4 -tu4 /dev/urandom | tr -d ' ')}
export SIGHTLINE_TEST_SEED=$seed
# Each CPU: qemu's -cpu, the targets Highway must report (best first), the best one's vector bytes,
# and the targets whose kernels run there (each SVE target at every vector length; NEON and the
# scalar fallback once, on a CPU without SVE).
runs=(
  "max,sve-max-vq=1|sve2_128,sve2,sve,neon,scalar|16|sve2_128 sve2 sve"                  # 128-bit (Neoverse N2/V2 class)
  "max,sve-max-vq=2|sve_256,sve2,sve,neon,scalar|32|sve_256 sve2 sve"                    # 256-bit (Neoverse V1 class)
  "max,sve-max-vq=4|sve2,sve,neon,scalar|64|sve2 sve"                                    # 512-bit
  "max,sve-max-vq=16,sve-default-vector-length=256|sve2,sve,neon,scalar|256|sve2 sve"    # 2048-bit, the architectural maximum
  "a64fx|sve,neon,scalar|64|"                                                             # SVE without SVE2: the target check only
  "max,sve=off|neon,scalar|16|neon scalar"                                               # NEON only (Cortex-A7x class)
)
logs=$root/$build_dir/qemu-logs
rm -rf "$logs" && mkdir -p "$logs"
echo "test-arm64: seed $seed; ${#runs[@]} emulated CPUs, $jobs at a time"
run_one() {  # index, spec, gtest arguments...
  local i=$1 spec=$2; shift 2
  local cpu expect bytes targets filter
  IFS='|' read -r cpu expect bytes targets <<< "$spec"
  filter="SimdTargets.*"
  for t in $targets; do filter+=":*/$t"; done
  local t0=$SECONDS
  if SIGHTLINE_EXPECT_TARGETS=$expect SIGHTLINE_EXPECT_VECTOR_BYTES=$bytes \
      qemu-aarch64 -L /usr/aarch64-linux-gnu -cpu "$cpu" "$tests" --gtest_filter="$filter" "$@" > "$logs/$i.log" 2>&1; then
    echo "  ok    -cpu $cpu: $(grep -c '^\[       OK' "$logs/$i.log") tests (${targets:-targets only}) in $((SECONDS - t0)) s"
  else
    echo "  FAIL  -cpu $cpu (log: $logs/$i.log)"
    touch "$logs/$i.failed"
  fi
}
for i in "${!runs[@]}"; do
  while (( $(jobs -rp | wc -l) >= jobs )); do wait -n || true; done
  run_one "$i" "${runs[$i]}" "$@" &
done
wait
if compgen -G "$logs/*.failed" > /dev/null; then
  for marker in "$logs"/*.failed; do
    f=${marker%.failed}.log
    echo "---- $f"
    if grep -qE 'Failure|^\[  FAILED' "$f"; then grep -E -B2 -A8 'Failure|^\[  FAILED' "$f" | head -60; else tail -30 "$f"; fi
  done
  echo "test-arm64: FAILED (seed $seed; repeat with SIGHTLINE_TEST_SEED=$seed)" >&2
  exit 1
fi
echo "test-arm64: every ARM target equals the reference bit for bit (seed $seed); build $((built - start)) s, runs $(( $(date +%s) - built )) s"
