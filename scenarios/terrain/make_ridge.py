#!/usr/bin/env python3
"""Writes ridge.png, the heightmap of the ridge encounters (tests and scenarios/encounters_terrain.yaml).

A 16-bit one-channel PNG, 5 m cells, altitude = value * 0.01 m: a flat plain at 0 m crossed by one
straight ridge running north-south, 70 m high (30 m above the 40 m flight), 1.2 km long, with a
Gaussian cross-section of sigma 30 m and ends that fall off over 100 m. The plain is 1.6 km
north-south by 1 km east-west, the ridge's crest on its middle column, so that origin_east = -500
puts the crest at east 0 and a turn either way stays over known ground. Rerun it to regenerate the
file (the result is deterministic).
"""
import pathlib

import cv2
import numpy as np

CELL = 5.0                       # metres per pixel
ROWS, COLS = 321, 201            # 1.6 km north-south x 1 km east-west
PEAK, SIGMA = 70.0, 30.0         # metres
HALF_LENGTH, FALL = 600.0, 100.0  # the crest's half length and how far its ends fall off

r, c = np.mgrid[0:ROWS, 0:COLS].astype(np.float64)
across = (c - (COLS - 1) / 2) * CELL
along = np.abs((r - (ROWS - 1) / 2) * CELL)
ends = np.clip(1 - (along - (HALF_LENGTH - FALL)) / FALL, 0, 1)
height = PEAK * np.exp(-across**2 / (2 * SIGMA**2)) * ends
out = pathlib.Path(__file__).with_name("ridge.png")
if not cv2.imwrite(str(out), np.round(height / 0.01).astype(np.uint16)):
    raise SystemExit(f"could not write {out}")
print(f"{out}: {COLS} x {ROWS} px, {CELL} m cells, crest {PEAK} m, {2 * HALF_LENGTH:g} m long")
