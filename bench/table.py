#!/usr/bin/python3
"""Turns sightline_bench's JSON (--benchmark_out) into a markdown table and checks the targets.

Usage: bench/table.py [bench/results/latest.json]

Each row is one benchmark: its median wall-clock time over the repetitions (the single run's time
without repetitions) and the ratio to cv::cornerHarris on a Mat at the same size and thread count
(below 1: faster than OpenCV). Skipped benchmarks show their reason. After the table come the
performance targets of bench/README.md, each marked met or not met from these numbers.
"""

import json
import statistics
import sys

MS_PER_UNIT = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
BASELINE = "opencv/cornerHarris:mat"


def base_name(name):
    """harris/simd:avx2/640x480/threads:1/real_time -> harris/simd:avx2/640x480/threads:1"""
    return name[: -len("/real_time")] if name.endswith("/real_time") else name


def split_name(name):
    """-> (variant, size, threads), e.g. ("harris/simd:avx2", "640x480", "1")."""
    parts = base_name(name).split("/")
    if len(parts) < 3 or not parts[-1].startswith("threads:"):
        return base_name(name), "", "?"  # not one of ours: keep it, without a baseline
    return "/".join(parts[:-2]), parts[-2], parts[-1].split(":", 1)[1]


def load(path):
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    rows = {}  # run name -> {"runs": [ms...], "median": ms or None, "error": str or None}
    for b in data.get("benchmarks", []):
        name = base_name(b.get("run_name", b["name"]))
        row = rows.setdefault(name, {"runs": [], "median": None, "error": None})
        if b.get("error_occurred"):
            row["error"] = b.get("error_message", "error")
            continue
        ms = b["real_time"] * MS_PER_UNIT[b.get("time_unit", "ns")]
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                row["median"] = ms
        else:
            row["runs"].append(ms)
    for row in rows.values():
        if row["median"] is None and row["runs"]:
            row["median"] = statistics.median(row["runs"])
    return data.get("context", {}), rows


def spread(runs):
    """(max - min) / median of the repetitions, as a percentage: how much to trust the median."""
    if len(runs) < 2:
        return ""
    return f"{100.0 * (max(runs) - min(runs)) / statistics.median(runs):.0f}%"


def ordered(rows, context):
    """Rows by size, then threads, then backend (scalar, SIMD targets best first, OpenCL, OpenCV),
    whatever order the runs came in (random interleaving shuffles them)."""
    variants = ["harris/scalar"]
    variants += [f"harris/simd:{t}" for t in context.get("sightline_simd_targets", "").split(",") if t]
    variants += ["harris/opencl:mat", "harris/opencl:umat", BASELINE, "opencv/cornerHarris:umat"]

    def key(name):
        variant, size, threads = split_name(name)
        w, _, h = size.partition("x")
        pixels = int(w) * int(h) if w.isdigit() and h.isdigit() else 0
        rank = variants.index(variant) if variant in variants else len(variants)
        return (pixels, threads, rank, name)

    return sorted(rows, key=key)


def table(rows, context):
    lines = [
        "| benchmark | median (ms) | vs cv::cornerHarris Mat | spread |",
        "|---|---:|---:|---:|",
    ]
    for name in ordered(rows, context):
        row = rows[name]
        variant, size, threads = split_name(name)
        if row["error"]:
            lines.append(f"| `{name}` | skipped: {row['error']} | | |")
            continue
        base = rows.get(f"{BASELINE}/{size}/threads:{threads}")
        ratio = ""
        if base and base["median"] and not base["error"]:
            ratio = f"{row['median'] / base['median']:.3f}"
        lines.append(f"| `{name}` | {row['median']:.3f} | {ratio} | {spread(row['runs'])} |")
    return "\n".join(lines)


def median_of(rows, name):
    row = rows.get(name)
    return row["median"] if row and not row["error"] else None


def targets(context, rows):
    """The README's targets, each with the measured numbers and met / NOT MET."""
    out = []

    def verdict(ok):
        return "met" if ok else "NOT MET"

    simd = context.get("sightline_simd_targets", "").split(",")[0]
    if simd:
        t = median_of(rows, f"harris/simd:{simd}/640x480/threads:1")
        cv = median_of(rows, f"{BASELINE}/640x480/threads:1")
        if t and cv:
            out.append(f"- SIMD ({simd}) at 1 thread <= 1/10 of cv::cornerHarris at 640x480: "
                       f"{t:.3f} ms vs {cv:.3f} ms = 1/{cv / t:.1f}: {verdict(t * 10 <= cv)}")
        one = median_of(rows, f"harris/simd:{simd}/1280x720/threads:1")
        two = median_of(rows, f"harris/simd:{simd}/1280x720/threads:2")
        if one and two:
            out.append(f"- SIMD ({simd}) 2 threads >= 1.8x 1 thread at 1280x720: "
                       f"{one:.3f} ms / {two:.3f} ms = {one / two:.2f}x: {verdict(one >= 1.8 * two)}")
    for size in ("640x480", "1280x720"):
        for threads in ("1", "2"):
            ours = median_of(rows, f"harris/opencl:umat/{size}/threads:{threads}")
            theirs = median_of(rows, f"opencv/cornerHarris:umat/{size}/threads:{threads}")
            if ours and theirs:
                out.append(f"- OpenCL UMat faster than OpenCV's UMat cornerHarris, {size} "
                           f"threads:{threads}: {ours:.3f} ms vs {theirs:.3f} ms "
                           f"({theirs / ours:.2f}x): {verdict(ours < theirs)}")
    return "\n".join(out)


def main(argv):
    path = argv[1] if len(argv) > 1 else "bench/results/latest.json"
    try:
        context, rows = load(path)
    except (OSError, ValueError) as e:
        print(f"{path}: {e}", file=sys.stderr)
        return 1
    if not rows:
        print(f"{path}: no benchmarks", file=sys.stderr)
        return 1
    print(table(rows, context))
    checks = targets(context, rows)
    if checks:
        print("\nTargets:\n" + checks)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
