#!/usr/bin/env python3
"""Writes hill.png, the heightmap of scenarios/encounters.yaml's "hill" encounter.

A 16-bit one-channel PNG, 2.5 m cells, altitude = value * 0.01 m: a flat plain at 0 m with one round
hill at its centre, 75 m high (35 m above the 40 m flight), a Gaussian of sigma 35 m. 800 m east-west
by 700 m north-south, so that the hill can be moved 50 m off the path (origin_north) and the plain
still covers every flown path. Rerun it to regenerate the file (the result is deterministic).
"""
import pathlib

import cv2
import numpy as np

CELL = 2.5                 # metres per pixel
ROWS, COLS = 281, 321      # 700 m x 800 m, the hill's centre on pixel (140, 160)
PEAK, SIGMA = 75.0, 35.0   # metres

r, c = np.mgrid[0:ROWS, 0:COLS].astype(np.float64)
d2 = ((r - (ROWS - 1) / 2) * CELL) ** 2 + ((c - (COLS - 1) / 2) * CELL) ** 2
height = PEAK * np.exp(-d2 / (2 * SIGMA**2))
out = pathlib.Path(__file__).with_name("hill.png")
if not cv2.imwrite(str(out), np.round(height / 0.01).astype(np.uint16)):
    raise SystemExit(f"could not write {out}")
print(f"{out}: {COLS} x {ROWS} px, {CELL} m cells, peak {PEAK} m")
