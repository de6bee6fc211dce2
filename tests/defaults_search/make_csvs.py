#!/usr/bin/python3
"""Writes the two CSVs of issue 16's defaults check (scripts/defaults-search.py) into data/ beside this file.

Both have scales far from 1 so that only standardisation makes one profile fit them:
  tiny1d.csv  D = 1, x uniform in [0, 4e-3] (inputs of size 1e-3), y = sin(2πx / 1e-3) + 0.1·N(0, 1),
              600 rows, header x,y.
  wide12.csv  D = 12, inputs of size 1e4: u uniform in [-1, 1]^12, x1..x3 = 1e4·u1..u3, and x4..x12 =
              1e4·(u4..u12 through a random rotation), so every one of those mixes the nine;
              y1 = sin(π x1/1e4) + (x2/1e4)(x3/1e4) + 0.1·N, y2 = cos(π x4/1e4)(x5/1e4) + 0.5 x1/1e4 + 0.1·N,
              2000 rows, header x1..x12,y1,y2.
Seeded (numpy's default_rng(16)): rerunning writes the same bytes.  /usr/bin/python3 make_csvs.py
Needs Debian's python3-numpy.
"""
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def write(name, header, columns):
    path = os.path.join(HERE, "data", name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    np.savetxt(path, np.column_stack(columns), fmt="%.6g", delimiter=",", header=",".join(header), comments="")


def tiny1d(rng):
    x = 4e-3 * rng.uniform(size=600)
    y = np.sin(2 * np.pi * x / 1e-3) + 0.1 * rng.standard_normal(600)
    write("tiny1d.csv", ["x", "y"], [x, y])


def wide12(rng):
    n = 2000
    u = rng.uniform(-1.0, 1.0, size=(n, 12))
    rotation, _ = np.linalg.qr(rng.standard_normal((9, 9)))
    u[:, 3:] = u[:, 3:] @ rotation
    x = 1e4 * u
    y1 = np.sin(np.pi * x[:, 0] / 1e4) + (x[:, 1] / 1e4) * (x[:, 2] / 1e4) + 0.1 * rng.standard_normal(n)
    y2 = np.cos(np.pi * x[:, 3] / 1e4) * (x[:, 4] / 1e4) + 0.5 * x[:, 0] / 1e4 + 0.1 * rng.standard_normal(n)
    write("wide12.csv", [f"x{i}" for i in range(1, 13)] + ["y1", "y2"], [x, y1, y2])


if __name__ == "__main__":
    rng = np.random.default_rng(16)
    tiny1d(rng)
    wide12(rng)
