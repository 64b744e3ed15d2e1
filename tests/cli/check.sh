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
# A TIFF header claiming 60000 x 60000 pixels, more than OpenCV's imread allows (it throws).
python3 - "$scratch/huge.tiff" <<'PY'
import struct, sys
tags = [(256, 4, 60000), (257, 4, 60000), (258, 3, 8), (259, 3, 1), (262, 3, 1), (273, 4, 8), (277, 3, 1),
        (278, 4, 60000), (279, 4, 3600000000)]
data = b"II*\x00" + struct.pack("<IH", 8, len(tags))
for tag, kind, value in tags:
    data += struct.pack("<HHI", tag, kind, 1) + (struct.pack("<HH", value, 0) if kind == 3 else struct.pack("<I", value))
open(sys.argv[1], "wb").write(data + struct.pack("<I", 0))
PY
expect_failure "cannot be decoded" harris "$scratch/huge.tiff" -o "$scratch/none.png"
test ! -e "$scratch/none.png" && test ! -e "$scratch/none.txt"

# `sightline campaign` hands its arguments to the Python package: its help and its errors come back.
"$cli" campaign --help > "$scratch/campaign_help.txt"
grep -q -- "--scheduler" "$scratch/campaign_help.txt"
printf 'runs: 3\nvariables:\n  x: {uniform: [2, 1]}\n' > "$scratch/bad_campaign.yaml"
expect_failure "bad_campaign.yaml:3: variables.x.uniform: low must be below high" campaign "$scratch/bad_campaign.yaml" --out "$scratch/campaign"
set +e; "$cli" campaign "$scratch/bad_campaign.yaml" --out "$scratch/campaign" > /dev/null 2>&1; status=$?; set -e
test "$status" -eq 2 || { echo "campaign: bad file exit code $status, expected 2"; exit 1; }
test ! -e "$scratch/campaign"
ls "$scratch" | grep -q '\.tmp$' && { echo "a temporary file was left behind"; exit 1; }
echo "cli check passed"
