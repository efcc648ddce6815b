#!/usr/bin/env python3
"""Open3D segment_plane on the mOSD Kinect clouds: table-plane precision and recall.

The peer of `cargo run --release -p sensorkit --example plane_evaluation [THRESHOLD]`: the same
clouds, the same threshold, 3-point samples, 1000 iterations at most, probability 0.99, the
largest plane. Labels 1-9 are the table.

Run:  python3 crates/sensorkit/benches/peers/open3d_mosd_planes.py [THRESHOLD] [DATA_DIR]
"""
import gzip
import os
import sys
import time

import numpy as np
import open3d as o3d

threshold = float(sys.argv[1]) if len(sys.argv) > 1 else 0.01
root = os.environ.get("SENSORKIT_DATA") or os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../../../shared/data")
data = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "mosd-tabletop-segmentation")
o3d.utility.random.seed(0)
print(f"open3d {o3d.__version__}, threshold {threshold} m, largest plane, seed 0")
print("| cloud | valid points | table points | plane inliers | precision | recall | ms |")
print("|---|---|---|---|---|---|---|")
for name in sorted(f for f in os.listdir(data) if f.endswith(".pcd.gz")):
    with gzip.open(os.path.join(data, name), "rt") as f:
        lines = f.read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("DATA")) + 1
    arr = np.array([l.split() for l in lines[start:]], dtype=np.float64)
    xyz, label = arr[:, :3], arr[:, 4].astype(int)
    ok = np.isfinite(xyz).all(axis=1)
    xyz, label = xyz[ok], label[ok]
    table = (label >= 1) & (label <= 9)
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
    t0 = time.perf_counter()
    _, inliers = pc.segment_plane(threshold, 3, 1000, probability=0.99)
    ms = (time.perf_counter() - t0) * 1e3
    inliers = np.asarray(inliers)
    hit = int(table[inliers].sum())
    print(f"| {name.replace('.ascii.pcd.gz', '')} | {len(xyz)} | {int(table.sum())} | {len(inliers)} | "
          f"{hit / max(len(inliers), 1):.4f} | {hit / max(int(table.sum()), 1):.4f} | {ms:.1f} |")
