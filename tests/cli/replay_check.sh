#!/usr/bin/env bash
# Recorded flights end to end (issue 12): `sightline fly --record` on 20 s of the short scenario
# (telemetry noise on), then `sightline replay` of the recording gives the live run's cylinders and
# decisions byte for byte and the same features; bad inputs exit 2 with their message and write
# nothing. Usage: replay_check.sh <sightline binary> <source dir> <scratch dir> <python3>
set -euo pipefail
cli=$1 source=$2 scratch=$3 python=$4
rm -rf "$scratch" && mkdir -p "$scratch"
short=$source/scenarios/paper_short.yaml
rec=$scratch/rec

"$cli" fly "$short" --set duration_s=20 --set telemetry_noise.position_m=0.05 --set telemetry_noise.attitude_deg=0.02 \
  --out "$scratch/live" --record "$rec" --no-video --no-figures --quiet > "$scratch/fly.log" 2>&1 || { cat "$scratch/fly.log"; exit 1; }
for f in video.mkv telemetry.csv calibration.yaml mount.yaml waypoints.csv settings.json; do
  [[ -s "$rec/$f" ]] || { echo "the recording lacks $f"; exit 1; }
done
head -c 4 "$rec/video.mkv" | od -An -tx1 | grep -q "1a 45 df a3" || { echo "video.mkv is not a Matroska file"; exit 1; }

replay=("$cli" replay "$rec/video.mkv" "$rec/telemetry.csv" --calibration "$rec/calibration.yaml" --mount "$rec/mount.yaml"
        --waypoints "$rec/waypoints.csv" --settings "$rec/settings.json")
"${replay[@]}" --out "$scratch/replayed" > "$scratch/replay.log" 2>&1 || { cat "$scratch/replay.log"; exit 1; }
for f in cylinders.csv decisions.csv; do
  cmp "$scratch/live/$f" "$scratch/replayed/$f" || { echo "replay differs from the live run in $f"; exit 1; }
done
for f in features.csv trajectory.csv overhead.png overlay.mp4 summary.json; do
  [[ -s "$scratch/replayed/$f" ]] || { echo "replay did not write $f"; exit 1; }
done
grep -q "Replayed 300 frames" "$scratch/replay.log" || { echo "unexpected replay report:"; cat "$scratch/replay.log"; exit 1; }
"$python" - "$scratch/live/features.csv" "$scratch/replayed/features.csv" <<'PY'
import csv, sys
cols = ("id", "north", "east", "down", "track_length", "observations", "frame")
live, replayed = ([tuple(r[c] for c in cols) for r in csv.DictReader(open(p))] for p in sys.argv[1:])
assert live == replayed and len(live) > 50, "features differ"
print(f"replay check: {len(live)} features, cylinders and decisions identical to the live run")
PY

# Bad input: exit 2, the message names the problem, no output folder.
expect_bad() {  # expect_bad <expected message part> <replay args...>
  local want=$1; shift
  local code=0
  "$cli" replay "$@" --out "$scratch/bad" --quiet > "$scratch/bad.txt" 2>&1 || code=$?
  [[ $code == 2 ]] || { echo "expected exit 2, got $code for: $*"; cat "$scratch/bad.txt"; exit 1; }
  grep -q -- "$want" "$scratch/bad.txt" || { echo "missing '$want' in:"; cat "$scratch/bad.txt"; exit 1; }
  [[ ! -e "$scratch/bad" ]] || { echo "output left behind for: $*"; exit 1; }
}
args=("$rec/telemetry.csv" --calibration "$rec/calibration.yaml")
expect_bad "video $scratch/none.mkv does not exist" "$scratch/none.mkv" "${args[@]}"
echo "not a video" > "$scratch/text.mkv"
expect_bad "cannot be opened by OpenCV's VideoCapture" "$scratch/text.mkv" "${args[@]}"
expect_bad "telemetry $scratch/none.csv does not exist" "$rec/video.mkv" "$scratch/none.csv" --calibration "$rec/calibration.yaml"
cut -d, -f1-3,5- "$rec/telemetry.csv" > "$scratch/nodown.csv"
expect_bad "missing position columns" "$rec/video.mkv" "$scratch/nodown.csv" --calibration "$rec/calibration.yaml"
sed 's/image_height: 240/image_height: 480/' "$rec/calibration.yaml" > "$scratch/cal480.yaml"
expect_bad "is for 320x480 images, but the video's frames are 320x240" "$rec/video.mkv" "$rec/telemetry.csv" --calibration "$scratch/cal480.yaml"
expect_bad "is outside the telemetry log" "$rec/video.mkv" "${args[@]}" --time-offset -5
expect_bad "fps must be positive" "$rec/video.mkv" "${args[@]}" --fps -1
expect_bad "waypoints $scratch/none.csv does not exist" "$rec/video.mkv" "${args[@]}" --waypoints "$scratch/none.csv"
find "$scratch" -name '.*partial*' | grep -q . && { echo "temporary files left behind"; exit 1; }
echo "replay check passed"
