#!/usr/bin/env python3
"""GTSAM's batch optimum of the Victoria Park graph, as the reference of sensorkit's EKF-SLAM.

Reads victoria_park_gtsam_graph.txt(.gz) (ODOMETRY covariances, LANDMARK sightings turned into
bearing-range factors exactly as GTSAM's loader does: sigma_r = sqrt(v1), sigma_b = sqrt(v1/10)),
runs iSAM2 incrementally (one update per pose), then Levenberg-Marquardt seeded with iSAM2's
estimate (LM from chained odometry stops in a poor local minimum). Writes the trees and every
10th pose of the optimum:

    tree ID X Y
    pose ID X Y THETA

Usage: python3 scripts/victoria_gtsam_reference.py [GRAPH] [OUT]
Defaults: ../shared/data/victoria-park/victoria_park_gtsam_graph.txt.gz,
          crates/sensorkit/tests/data/victoria_gtsam_reference.txt
"""
import gzip
import math
import sys
import time

import gtsam
import numpy as np

X = gtsam.symbol_shorthand.X
L = gtsam.symbol_shorthand.L


def read(path):
    opener = gzip.open if path.endswith(".gz") else open
    odo, sight = [], {}
    with opener(path, "rt") as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "ODOMETRY":
                i, j = int(t[1]), int(t[2])
                v = [float(x) for x in t[3:]]
                c = np.array([[v[3], v[4], v[5]], [v[4], v[6], v[7]], [v[5], v[7], v[8]]])
                odo.append((i, j, gtsam.Pose2(v[0], v[1], v[2]), c))
            elif t[0] == "LANDMARK":
                i, l = int(t[1]), int(t[2])
                lx, ly, v1, _, v3 = (float(x) for x in t[3:8])
                assert abs(v1 - v3) < 1e-4
                sight.setdefault(i, []).append((l, math.atan2(ly, lx), math.hypot(lx, ly), math.sqrt(v1 / 10), math.sqrt(v1)))
    return odo, sight


def main():
    graph_path = sys.argv[1] if len(sys.argv) > 1 else "../shared/data/victoria-park/victoria_park_gtsam_graph.txt.gz"
    out_path = sys.argv[2] if len(sys.argv) > 2 else "crates/sensorkit/tests/data/victoria_gtsam_reference.txt"
    odo, sight = read(graph_path)
    params = gtsam.ISAM2Params()
    params.setRelinearizeThreshold(0.01)
    isam = gtsam.ISAM2(params)
    full = gtsam.NonlinearFactorGraph()
    est = {0: gtsam.Pose2()}
    trees = {}

    def step(pose_id, factors, values):
        for l, b, r, sb, sr in sight.get(pose_id, []):
            noise = gtsam.noiseModel.Diagonal.Sigmas(np.array([sb, sr]))
            factors.add(gtsam.BearingRangeFactor2D(X(pose_id), L(l), gtsam.Rot2(b), r, noise))
            if l not in trees:
                p = est[pose_id].transformFrom(gtsam.Point2(r * math.cos(b), r * math.sin(b)))
                trees[l] = p
                values.insert(L(l), p)

    t0 = time.process_time()
    f, v = gtsam.NonlinearFactorGraph(), gtsam.Values()
    f.add(gtsam.PriorFactorPose2(X(0), gtsam.Pose2(), gtsam.noiseModel.Diagonal.Sigmas(np.array([1e-3, 1e-3, 1e-4]))))
    v.insert(X(0), gtsam.Pose2())
    step(0, f, v)
    isam.update(f, v)
    full.push_back(f)
    for i, j, d, c in odo:
        f, v = gtsam.NonlinearFactorGraph(), gtsam.Values()
        f.add(gtsam.BetweenFactorPose2(X(i), X(j), d, gtsam.noiseModel.Gaussian.Covariance(c)))
        est[j] = est[i].compose(d)
        v.insert(X(j), est[j])
        step(j, f, v)
        isam.update(f, v)
        full.push_back(f)
        cur = isam.calculateEstimatePose2(X(j))
        est[j] = cur
    isam_result = isam.calculateEstimate()
    t_isam = time.process_time() - t0
    t1 = time.process_time()
    lm = gtsam.LevenbergMarquardtOptimizer(full, isam_result, gtsam.LevenbergMarquardtParams())
    result = lm.optimize()
    t_lm = time.process_time() - t1
    print(f"poses {len(est)}, trees {len(trees)}, factors {full.size()}")
    print(f"iSAM2 {t_isam:.1f} s CPU, error {full.error(isam_result):.2f}; LM from iSAM2 {t_lm:.1f} s CPU, error {full.error(result):.2f}")
    with open(out_path, "w") as out:
        out.write("# GTSAM batch optimum of victoria_park.txt (iSAM2, then LM seeded with it); scripts/victoria_gtsam_reference.py\n")
        out.write(f"# iSAM2 {t_isam:.1f} s CPU, LM {t_lm:.1f} s CPU, final error {full.error(result):.3f}\n")
        for l in sorted(trees):
            p = result.atPoint2(L(l))
            out.write(f"tree {l} {p[0]:.4f} {p[1]:.4f}\n")
        for i in sorted(est):
            if i % 10 == 0:
                p = result.atPose2(X(i))
                out.write(f"pose {i} {p.x():.4f} {p.y():.4f} {p.theta():.6f}\n")
    print("wrote", out_path)


if __name__ == "__main__":
    main()
