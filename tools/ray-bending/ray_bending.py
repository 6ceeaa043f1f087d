#!/usr/bin/env python3
"""How much a bent ray differs from sbnav's straight-path travel time.

Traces the eigenray between depths A and B at horizontal distance X through a `depth_m,c_mps`
profile (c linear between points, constant beyond the ends, as sbnav reads it), in thin
constant-c layers with Snell's law (cos(theta) / c constant), shooting on the ray parameter.
Prints the straight-path travel time (length times the harmonic-mean slowness, what the
simulator uses), the ray's travel time, their difference as range, and how far the ray departs
from the chord.

    tools/ray-bending/ray_bending.py missions/profiles/fig6_like.csv --depths 1 500 --horizontal 500
"""
import argparse
import math


def read_profile(path):
    pts = []
    for line in open(path):
        t = line.strip()
        if not t or t.startswith("#"):
            continue
        a, b = t.split(",")
        try:
            pts.append((float(a), float(b)))
        except ValueError:
            continue  # header
    return pts


def c_at(pts, z):
    if z <= pts[0][0]:
        return pts[0][1]
    for (z0, c0), (z1, c1) in zip(pts, pts[1:]):
        if z <= z1:
            return c0 + (c1 - c0) * (z - z0) / (z1 - z0)
    return pts[-1][1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("profile")
    ap.add_argument("--depths", nargs=2, type=float, required=True, metavar=("A", "B"))
    ap.add_argument("--horizontal", type=float, required=True, metavar="X")
    ap.add_argument("--layers", type=int, default=200000)
    args = ap.parse_args()
    pts = read_profile(args.profile)
    za, zb = sorted(args.depths)
    x_goal = args.horizontal
    dz = (zb - za) / args.layers
    cs = [c_at(pts, za + (i + 0.5) * dz) for i in range(args.layers)]
    slowness = sum(dz / c for c in cs) / (zb - za)
    t_straight = math.hypot(x_goal, zb - za) * slowness

    def shoot(p):
        x = t = 0.0
        for c in cs:
            s = c * p
            r = math.sqrt(1.0 - s * s)
            x += dz * s / r
            t += dz / (c * r)
        return x, t

    lo, hi = 0.0, 0.999999 / max(cs)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if shoot(mid)[0] < x_goal:
            lo = mid
        else:
            hi = mid
    x_ray, t_ray = shoot(lo)
    departure = x = 0.0
    for i, c in enumerate(cs):
        s = c * lo
        x += dz * s / math.sqrt(1.0 - s * s)
        departure = max(departure, abs(x - x_goal * (i + 1) / args.layers))
    print(f"harmonic-mean c {1.0 / slowness:.3f} m/s; straight-path time {t_straight * 1e3:.6f} ms")
    print(f"ray time {t_ray * 1e3:.6f} ms (ray reaches {x_ray:.3f} m)")
    print(f"difference {(t_straight - t_ray) * 1e6:.2f} us = {(t_straight - t_ray) / slowness * 100:.2f} cm of range")
    print(f"largest horizontal departure of the ray from the chord {departure:.2f} m")


if __name__ == "__main__":
    main()
