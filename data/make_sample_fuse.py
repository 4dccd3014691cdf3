#!/usr/bin/env python3
"""Writes data/sample_fuse.jsonl: a short, deterministic log of hypothesis clouds for `contactfuse fuse`.

Scenario (0.5 s at 20 Hz): a hand presses an object at two points, A on the thumb tip and B on the
index tip. Four sources report every frame:
  tactile       regular, multi-contact: a 3x3 taxel patch at each contact, value law (Eq. 4.4)
  force_torque  regular, single-contact: 40 samples along the line of action through A, 1/n each
                (Eq. 4.1), with the measured force vector
  simulator     support, constant 0.5 at both contacts (Sec. 4.5.2)
  free_space    null: a slab of voxels above the hand where nothing can touch (Sec. 4.2.1)
From t = 0.35 s the tactile pads drop out and are detached; the rest go on.
Run it from anywhere: python3 data/make_sample_fuse.py
"""
import json
import math
import os
import random

VOXEL = 0.005
A = (0.4200, 0.1000, 0.3000)
B = (0.4500, 0.1600, 0.3050)


def r(x):
    return round(x, 6)


def patch(centre, peak, rng):
    points, values = [], []
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            points.append([r(centre[0] + i * VOXEL), r(centre[1] + j * VOXEL), r(centre[2])])
            values.append(peak / (1 + abs(i) + abs(j)) + rng.uniform(0.0, 0.02))
    return points, values


def main():
    rng = random.Random(7)
    records = [{"sources": ["tactile", "force_torque", "simulator", "free_space"]}]
    for k in range(10):
        t = round(0.05 * k, 3)
        if k < 7:
            pa, va = patch(A, 1.0, rng)
            pb, vb = patch(B, 0.8, rng)
            values = va + vb
            top = max(values)
            records.append({"t": t, "source": "tactile", "points": pa + pb,
                            "likelihood": [r(v / top) for v in values]})  # Eq. 4.4
        elif k == 7:
            records.append({"t": t, "source": "tactile", "detach": True})
        force = (0.0, 0.0, -4.0 - 0.1 * k)
        line = []
        for s in range(40):  # line of action through A, along the force direction
            u = (s - 20) * 0.0025
            line.append([r(A[0] + rng.gauss(0, 0.0005)), r(A[1] + rng.gauss(0, 0.0005)), r(A[2] + u)])
        records.append({"t": r(t + 0.001), "source": "force_torque", "points": line,
                        "likelihood": r(1.0 / len(line)), "force": [list(force)] * len(line)})
        sim = [[r(c[0] + dx), r(c[1] + dy), r(c[2])] for c in (A, B)
               for dx in (-VOXEL, 0, VOXEL) for dy in (-VOXEL, 0, VOXEL)]
        records.append({"t": r(t + 0.002), "source": "simulator", "type": "support", "points": sim,
                        "likelihood": 0.5})
        slab = [[r(0.40 + i * VOXEL), r(0.08 + j * VOXEL), 0.36] for i in range(12) for j in range(20)]
        records.append({"t": r(t + 0.003), "source": "free_space", "type": "null", "points": slab,
                        "likelihood": 1.0})
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sample_fuse.jsonl")
    with open(path, "w") as f:
        for rec in records:
            f.write(json.dumps(rec, separators=(",", ":")) + "\n")
    print(f"wrote {path}: {len(records)} records")


if __name__ == "__main__":
    main()
