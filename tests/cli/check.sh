#!/usr/bin/env bash
# The main job end to end: `sightline harris` on the built-in scene agrees on every backend and
# writes its heat map; bad input fails with a message and leaves no output behind.
# Usage: check.sh <sightline binary> <scratch dir>
set -euo pipefail
cli=$1 scratch=$2
rm -rf "$scratch" && mkdir -p "$scratch"

"$cli" harris --repeat 2 -o "$scratch/heat.png" > "$scratch/out.txt"
grep -q "identical bits" "$scratch/out.txt"
! grep -q "DIFFERENT" "$scratch/out.txt"
grep -q "cv::cornerHarris" "$scratch/out.txt"
head -c 4 "$scratch/heat.png" | grep -q PNG  # the PNG signature

expect_failure() {  # expect_failure <expected message part> <args...>
  local want=$1; shift
  if "$cli" "$@" > "$scratch/fail.txt" 2>&1; then echo "expected failure: $*"; exit 1; fi
  grep -q -- "$want" "$scratch/fail.txt" || { echo "missing '$want' in:"; cat "$scratch/fail.txt"; exit 1; }
}
expect_failure "does not exist" harris "$scratch/missing.png" -o "$scratch/none.png"
expect_failure "block_size" harris --block-size 4 -o "$scratch/none.png"
expect_failure "not one of" harris --backends cuda -o "$scratch/none.png"
expect_failure "no image writer" harris -o "$scratch/none.txt"
echo "not an image" > "$scratch/bad.png"
expect_failure "cannot be read" harris "$scratch/bad.png" -o "$scratch/none.png"
test ! -e "$scratch/none.png" && test ! -e "$scratch/none.txt"
ls "$scratch" | grep -q '\.tmp$' && { echo "a temporary file was left behind"; exit 1; }
echo "cli check passed"
