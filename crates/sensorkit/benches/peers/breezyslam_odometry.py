#!/usr/bin/env python3
"""Plain-Python baseline for the BreezySLAM end-to-end odometry bench.

The same work as sensorkit's `breezyslam_exp1_parse_and_integrate`: decompress and parse every
line of exp1.dat.gz (time, ticks and 682 ranges, 0 mm -> inf, mm -> m), then dead-reckon the
encoder ticks with the exact-arc differential-drive model and propagate the 3x3 covariance
P = J1 P J1^T + J2 Q J2^T with Q from per-wheel variances k|dU| (k = 1e-4 m^2/m).

Usage: python3 crates/sensorkit/benches/peers/breezyslam_odometry.py [path/to/exp1.dat.gz] [repeats]
Prints the median, min and max wall time of `repeats` runs (default 5).
"""
import gzip
import math
import os
import statistics
import sys
import time

D, TICKS, B, K = 0.154, 4000.0, 0.33, 1e-4
CM = math.pi * D / TICKS


def parse(path):
    encoders, scans = [], []
    with gzip.open(path, "rt") as f:
        for line in f:
            fields = line.split()
            if not fields:
                continue
            if len(fields) < 706:
                raise ValueError("%s: %d fields" % (path, len(fields)))
            t = int(fields[0]) * 1e-6
            encoders.append((t, int(fields[2]), int(fields[3])))
            scans.append((t, [math.inf if r == 0.0 else r * 1e-3 for r in map(float, fields[24:706])]))
    return encoders, scans


def mat3(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def tr(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def integrate(encoders):
    x = y = th = 0.0
    p = [[0.0] * 3 for _ in range(3)]
    out = [(encoders[0][0], x, y, th, p)]
    for (_, l0, r0), (t, l1, r1) in zip(encoders, encoders[1:]):
        ul, ur = CM * (l1 - l0), CM * (r1 - r0)
        u, d = 0.5 * (ul + ur), (ur - ul) / B
        if abs(d) < 1e-9:
            f, g, df, dg = 1.0, 0.5 * d, -d / 3.0, 0.5
        else:
            s, c = math.sin(d), math.cos(d)
            f, g = s / d, (1.0 - c) / d
            df, dg = (d * c - s) / (d * d), (d * s - (1.0 - c)) / (d * d)
        dx, dy = u * f, u * g
        # Jacobian of the increment w.r.t. (uL, uR): J_u(3x2) * [[.5,.5],[-1/b,1/b]]
        ju = [[f, u * df], [g, u * dg], [0.0, 1.0]]
        jw = [[ju[i][0] * 0.5 - ju[i][1] / B, ju[i][0] * 0.5 + ju[i][1] / B] for i in range(3)]
        sl, sr = K * abs(ul), K * abs(ur)
        q = [[jw[i][0] * sl * jw[j][0] + jw[i][1] * sr * jw[j][1] for j in range(3)] for i in range(3)]
        s, c = math.sin(th), math.cos(th)
        j1 = [[1.0, 0.0, -dx * s - dy * c], [0.0, 1.0, dx * c - dy * s], [0.0, 0.0, 1.0]]
        j2 = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        a = mat3(mat3(j1, p), tr(j1))
        bq = mat3(mat3(j2, q), tr(j2))
        p = [[a[i][j] + bq[i][j] for j in range(3)] for i in range(3)]
        x, y = x + dx * c - dy * s, y + dx * s + dy * c
        th = math.atan2(math.sin(th + d), math.cos(th + d))
        out.append((t, x, y, th, p))
    return out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(here, "..", "..", "..", "..", "..", "shared", "data", "mines-paristech-breezyslam", "exp1.dat.gz")
    path = sys.argv[1] if len(sys.argv) > 1 else default
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        encoders, scans = parse(path)
        traj = integrate(encoders)
        times.append(time.perf_counter() - t0)
    last = traj[-1]
    print("poses %d scans %d final [%.4f, %.4f, %.4f] var_x %.6g" % (len(traj), len(scans), last[1], last[2], last[3], last[4][0][0]))
    print("breezyslam exp1 parse + integrate (pure Python): median %.1f ms, min %.1f ms, max %.1f ms over %d runs"
          % (1e3 * statistics.median(times), 1e3 * min(times), 1e3 * max(times), repeats))


if __name__ == "__main__":
    main()
