"""Draws how the front end's cost grows (docs/figures/scaling.png) from sightline_bench_scaling's JSON.

Usage: python3 bench/plot_scaling.py build/bench-results/scaling.json [docs/figures/scaling.png]
Left: Harris and selection (ms) against pixels, beside OpenCV's cornerHarris and goodFeaturesToTrack.
Right: tracking (ms) against features, refined and biquadratic, beside calcOpticalFlowPyrLK. Dotted
lines of slope 1 show what linear growth looks like.
"""
import json
import os
import sys
import tempfile
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    runs = json.load(open(path))["benchmarks"]
    series = defaultdict(dict)  # family -> {x: median ms}
    samples = defaultdict(list)
    for r in runs:
        if r.get("error_occurred") or r.get("run_type") == "aggregate" and r.get("aggregate_name") != "median":
            continue
        name = r.get("run_name", r["name"])
        family = name.split("/")[1]
        x = r["counters"]["pixels"] if "pixels" in r.get("counters", {}) else r.get("pixels", r.get("features"))
        ms = r["real_time"] * {"ms": 1, "us": 1e-3, "ns": 1e-6, "s": 1e3}[r["time_unit"]]
        if r.get("run_type") == "aggregate":
            series[family][x] = ms
        else:
            samples[(family, x)].append(ms)
    for (family, x), values in samples.items():
        series[family].setdefault(x, sorted(values)[len(values) // 2])
    return series


def main():
    src = sys.argv[1]
    dst = sys.argv[2] if len(sys.argv) > 2 else "docs/figures/scaling.png"
    series = load(src)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.4))
    panels = [
        (left, ["harris", "select", "cornerHarris", "goodFeaturesToTrack"], "pixels per frame"),
        (right, ["track_refined", "track_biquadratic", "calcOpticalFlowPyrLK"], "features tracked"),
    ]
    for ax, families, xlabel in panels:
        for family in families:
            points = sorted(series.get(family, {}).items())
            if not points:
                continue
            xs, ys = zip(*points)
            style = "--" if family in ("cornerHarris", "goodFeaturesToTrack", "calcOpticalFlowPyrLK") else "-"
            ax.plot(xs, ys, style, marker="o", label=family)
            ax.plot(xs, [ys[0] * x / xs[0] for x in xs], ":", color="grey", linewidth=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("ms, 1 thread")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    left.set_title("Harris and selection against frame size")
    right.set_title("Tracking against feature count (1920x1080)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(dst) or ".", exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=os.path.dirname(dst) or ".")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, dst)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


if __name__ == "__main__":
    main()
