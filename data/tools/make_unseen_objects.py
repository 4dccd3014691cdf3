#!/usr/bin/env python3
"""Writes data/objects/unseen/*.obj: objects that no default was tuned on, for the experiment's
generalisation table (docs/experiment.md, "Generalisation: other objects and seeds").

Each mesh is closed, wound counter-clockwise seen from outside, and written in an arbitrary rotation and
offset (not resting on z = 0, reference point away from the origin), so that `contactfuse experiment`
must find its resting pose (src/sim/resting_pose) before touching it:

  frustum   a truncated cone, radii 4.5 / 2 cm, 14 cm tall (lands on its slanted side)
  hexprism  a hexagonal prism, 3.5 cm circumradius, 15 cm long (lies on one of its six sides)
  lblock    an L-shaped block: a 12 x 6 x 4 cm base with a 4 x 6 x 10 cm upright at one end, given
            nearly upside down: the upright's top is unstable, so it topples onto its hull's slanted facet
  ball      a ball of 4 cm radius (an icosphere, 320 faces: rests on one of them)

Usage: python3 data/tools/make_unseen_objects.py   (from anywhere; rewrites the files)
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(os.path.dirname(HERE), "objects", "unseen")


def revolved(profile, segments):
    """A closed surface of revolution about z through (height, radius) profile points, capped."""
    v, f = [], []
    for h, r in profile:
        v += [(r * math.cos(2 * math.pi * k / segments), r * math.sin(2 * math.pi * k / segments), h) for k in range(segments)]
    for ring in range(len(profile) - 1):
        a, b = ring * segments, (ring + 1) * segments
        for k in range(segments):
            k2 = (k + 1) % segments
            f += [(a + k, a + k2, b + k2), (a + k, b + k2, b + k)]
    bottom, top = len(v), len(v) + 1
    v += [(0.0, 0.0, profile[0][0]), (0.0, 0.0, profile[-1][0])]
    last = (len(profile) - 1) * segments
    for k in range(segments):
        k2 = (k + 1) % segments
        f += [(bottom, k2, k), (top, last + k, last + k2)]
    return v, f


def l_block():
    """12 x 6 x 4 cm base (x in [0, 12], z in [0, 4]) with a 4 x 6 x 10 cm upright at x in [0, 4]
    (z up to 14), y in [-3, 3]; units cm, returned in metres. Faces as quads split in two."""
    # The outline in x-z, counter-clockwise seen from -y (x right, z up).
    outline = [(0, 0), (12, 0), (12, 4), (4, 4), (4, 14), (0, 14)]
    n = len(outline)
    v = [(x / 100, -0.03, z / 100) for x, z in outline] + [(x / 100, 0.03, z / 100) for x, z in outline]
    f = []
    # Caps: the L split into two rectangles; -y cap seen from -y counter-clockwise, +y cap reversed.
    for quad in [(0, 1, 2, 3), (0, 3, 4, 5)]:
        a, b, c, d = quad
        f += [(a, b, c), (a, c, d)]  # front (y = -3), normal -y
        f += [(n + a, n + c, n + b), (n + a, n + d, n + c)]  # back (y = +3), normal +y
    for k in range(n):
        k2 = (k + 1) % n
        f += [(k, n + k, n + k2), (k, n + k2, k2)]
    return v, f


def hex_prism():
    """Hexagonal prism about z, circumradius 3.5 cm, z in [0, 15] cm."""
    return revolved([(0.0, 0.035), (0.15, 0.035)], 6)


def frustum():
    return revolved([(0.0, 0.045), (0.14, 0.02)], 24)


def ball(radius=0.04, subdivisions=2):
    phi = (1 + math.sqrt(5)) / 2
    v = [(-1, phi, 0), (1, phi, 0), (-1, -phi, 0), (1, -phi, 0), (0, -1, phi), (0, 1, phi), (0, -1, -phi), (0, 1, -phi),
         (phi, 0, -1), (phi, 0, 1), (-phi, 0, -1), (-phi, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
         (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    norm = lambda p: tuple(c / math.sqrt(sum(x * x for x in p)) for c in p)
    v = [norm(p) for p in v]
    for _ in range(subdivisions):
        mid, nf = {}, []

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                mid[key] = len(v)
                v.append(norm(tuple((p + q) / 2 for p, q in zip(v[a], v[b]))))
            return mid[key]
        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return [tuple(radius * c for c in p) for p in v], f


def rotation(rx, ry, rz):
    """R = Rz(rz) Ry(ry) Rx(rx), angles in degrees."""
    a, b, c = (math.radians(t) for t in (rx, ry, rz))
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
    rx_ = [[1, 0, 0], [0, ca, -sa], [0, sa, ca]]
    ry_ = [[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]]
    rz_ = [[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]]
    mul = lambda p, q: [[sum(p[i][k] * q[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return mul(rz_, mul(ry_, rx_))


def write(name, mesh, comment, angles, offset):
    v, f = mesh
    r = rotation(*angles)
    placed = [tuple(sum(r[i][k] * p[k] for k in range(3)) + offset[i] for i in range(3)) for p in v]
    with open(os.path.join(OUT, name + ".obj"), "w") as out:
        out.write(f"# {comment}; rotated (x, y, z) = {angles} deg, offset {offset} m, not resting on z = 0.\n")
        out.write("# Not used to choose any default. Generated by data/tools/make_unseen_objects.py.\n")
        out.writelines(f"v {x:.7f} {y:.7f} {z:.7f}\n" for x, y, z in placed)
        out.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f)


def main():
    os.makedirs(OUT, exist_ok=True)
    write("frustum", frustum(), "truncated cone, radii 4.5 / 2 cm, 14 cm tall, 24 segments", (70, 10, 25), (0.3, -0.2, 0.5))
    write("hexprism", hex_prism(), "hexagonal prism, circumradius 3.5 cm, 15 cm long", (95, 0, -40), (-0.1, 0.05, 0.2))
    write("lblock", l_block(), "L-shaped block: 12 x 6 x 4 cm base, 4 x 6 x 10 cm upright at one end", (170, 10, 40),
          (0.02, 0.4, -0.1))
    write("ball", ball(), "ball, radius 4 cm (icosphere, 320 faces)", (33, 47, 11), (1.0, 1.0, 1.0))
    print("wrote data/objects/unseen/{frustum,hexprism,lblock,ball}.obj")


if __name__ == "__main__":
    main()
