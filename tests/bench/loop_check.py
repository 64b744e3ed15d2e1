"""The loop benchmark's own checks, run as a test: one Sightline row and the OpenCV row it is compared
with must map the building (each checks that before it times) and do comparable work, so that a change
that breaks the front end on rendered frames, or the comparison itself, fails here and not in a table.

Usage: loop_check.py BENCH_BINARY OUT_DIR
"""
import json
import pathlib
import subprocess
import sys


def main() -> int:
    binary, out_dir = sys.argv[1], pathlib.Path(sys.argv[2])
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / "loop.json"
    subprocess.run([binary, "--benchmark_filter=sightline_simd/threads:1|opencv_pyrlk/threads:1",
                    "--benchmark_min_time=0.01", f"--benchmark_out={out}", "--benchmark_out_format=json"],
                   check=True, stdout=subprocess.DEVNULL)
    rows = {b["name"]: b for b in json.loads(out.read_text())["benchmarks"]}
    failures = []
    for prefix in ("frontend/sightline_simd/threads:1", "frontend/opencv_pyrlk/threads:1"):
        row = next((r for name, r in rows.items() if name.startswith(prefix)), None)
        if row is None:
            failures.append(f"{prefix}: missing from the benchmark's output")
        elif row.get("error_occurred"):
            failures.append(f"{prefix}: {row.get('error_message')}")
        elif not (row["tracks"] > 100 and row["located"] > 1000 and row["cylinders"] >= 1 and row["fps"] > 0):
            failures.append(f"{prefix}: too little work: {row['tracks']:.0f} tracks per frame, "
                            f"{row['located']:.0f} localisations, {row['cylinders']:.0f} cylinders")
    sightline = next(r for n, r in rows.items() if n.startswith("frontend/sightline_simd"))
    opencv = next(r for n, r in rows.items() if n.startswith("frontend/opencv_pyrlk"))
    if not failures and not 0.5 < sightline["located"] / opencv["located"] < 2:
        failures.append(f"the front ends' work differs: {sightline['located']:.0f} against {opencv['located']:.0f} localisations")
    for f in failures:
        print("loop benchmark:", f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
