#!/usr/bin/env python3
"""sensorkit's stereo matchers beside OpenCV StereoBM / StereoSGBM on the Middlebury pairs.

Runs `sensorkit stereo` (the release binary) and OpenCV with comparable settings on the same
gray pairs, and scores every disparity map with the same code:

  bad-t   = fraction of ground-truth pixels whose estimate is missing or off by more than t px
  density = fraction of ground-truth pixels with an estimate
  "nonocc" columns use the occlusion mask derived from the right-view ground truth where the
  pair has one (teddy, cones): a left pixel is visible when dR(x - dL(x)) agrees with dL(x)
  within 1 px.

On motorcycle-2014 the metric depth z = f b / (d + doffs) is compared with the ground-truth depth.

Run from the repository root (after `cargo build --release -p sensorkit-cli`):
  python3 scripts/compare_opencv_stereo.py [--data ../shared/data/middlebury-stereo] [--markdown]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import cv2

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    parts = []
    pos = 0
    while len(parts) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        parts.append(data[start:pos].decode())
        pos += 1
    assert parts[0] == "Pf", path
    w, h, scale = int(parts[1]), int(parts[2]), float(parts[3])
    arr = np.frombuffer(data[pos:pos + 4 * w * h], dtype="<f4" if scale < 0 else ">f4").reshape(h, w)
    return np.flipud(arr).astype(np.float32)


def gray(path):
    img = cv2.imread(path, cv2.IMREAD_COLOR)
    return cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)


# name, left, right, GT, GT divisor, numDisparities, right-view GT (for the occlusion mask)
PAIRS = [
    ("tsukuba", "tsukuba/im3.png", "tsukuba/im4.png", "tsukuba/disp3.pgm", 16.0, 16, None),
    ("venus", "venus/im2.png", "venus/im6.png", "venus/disp2.pgm", 8.0, 32, None),
    ("teddy", "teddy/im2.png", "teddy/im6.png", "teddy/disp2.png", 4.0, 64, "teddy/disp6.png"),
    ("cones", "cones/im2.png", "cones/im6.png", "cones/disp2.png", 4.0, 64, "cones/disp6.png"),
    ("aloe", "aloe/aloeL.jpg", "aloe/aloeR.jpg", "aloe/aloeGT.png", 1.0, 224, None),
    ("motorcycle-2014", "motorcycle-2014/motorcycle_left.png", "motorcycle-2014/motorcycle_right.png",
     "motorcycle-2014/disp0GT.pfm", 1.0, 64, None),
]


def ground_truth(data, gt_file, div):
    path = os.path.join(data, gt_file)
    if path.endswith(".pfm"):
        gt = read_pfm(path)
        gt[~np.isfinite(gt)] = 0
        return gt
    raw = cv2.imread(path, cv2.IMREAD_UNCHANGED).astype(np.float32)
    if raw.ndim == 3:
        raw = raw[..., 0]
    return raw / div


def nonocc_mask(gt_left, gt_right):
    h, w = gt_left.shape
    xs = np.arange(w)[None, :].repeat(h, 0)
    xr = np.rint(xs - gt_left).astype(int)
    inside = (xr >= 0) & (xr < w) & (gt_left > 0)
    dr = np.zeros_like(gt_left)
    rows = np.arange(h)[:, None].repeat(w, 1)
    dr[inside] = gt_right[rows[inside], xr[inside]]
    return inside & (dr > 0) & (np.abs(dr - gt_left) <= 1.0)


def score(d, gt, mask=None):
    known = gt > 0
    if mask is not None:
        known &= mask
    n = int(known.sum())
    est = d[known]
    valid = np.isfinite(est) & (est >= 0)
    err = np.where(valid, np.abs(np.where(valid, est, 0) - gt[known]), np.inf)
    return {
        "n": n,
        "bad1": float((err > 1).mean()),
        "bad2": float((err > 2).mean()),
        "density": float(valid.mean()),
        "bad2_valid": float((err[valid] > 2).mean()) if valid.any() else float("nan"),
    }


def opencv_bm(L, R, ndisp):
    bm = cv2.StereoBM_create(numDisparities=ndisp, blockSize=15)
    bm.setDisp12MaxDiff(1)
    t = time.perf_counter()
    d = bm.compute(L, R).astype(np.float32) / 16.0
    dt = time.perf_counter() - t
    d[d < 0] = np.inf
    return d, dt


def opencv_sgbm(L, R, ndisp):
    bs = 5
    sg = cv2.StereoSGBM_create(minDisparity=0, numDisparities=ndisp, blockSize=bs, P1=8 * bs * bs, P2=32 * bs * bs,
                               disp12MaxDiff=1, uniquenessRatio=10, speckleWindowSize=100, speckleRange=2,
                               mode=cv2.STEREO_SGBM_MODE_SGBM)
    t = time.perf_counter()
    d = sg.compute(L, R).astype(np.float32) / 16.0
    dt = time.perf_counter() - t
    d[d < 0] = np.inf
    return d, dt


def sensorkit(binary, left, right, ndisp, method, tmp, extra=()):
    out = os.path.join(tmp, f"{method}.pfm")
    cmd = [binary, "stereo", left, right, "--max-disparity", str(ndisp), "--method", method, "--out", out, *extra]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed: {res.stderr}")
    info = json.loads(res.stdout)
    return read_pfm(out), info["time_ms"] / 1e3


def motorcycle_depth(data, d, gt):
    calib = {}
    for line in open(os.path.join(data, "motorcycle-2014/calib.txt")):
        if line.startswith("#") or not line.strip():
            continue
        k, v = line.split()
        calib[k] = float(v)
    f, b, doffs = calib["focal_length_px"], calib["baseline_mm"] / 1000.0, calib["principal_point_dx_px"]
    ok = (gt > 0) & np.isfinite(d) & (d >= 0)
    z = f * b / (d[ok] + doffs)
    zt = f * b / (gt[ok] + doffs)
    e = np.abs(z - zt)
    return {"median_abs_m": float(np.median(e)), "mean_rel": float(np.mean(e / zt)), "rmse_m": float(np.sqrt(np.mean(e ** 2))),
            "within_1pct": float(np.mean(e / zt < 0.01)), "n": int(ok.sum())}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data", "middlebury-stereo"))
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "sensorkit"))
    ap.add_argument("--json", help="also write all numbers here")
    a = ap.parse_args()
    cv2.setNumThreads(1)
    rows, depth_rows, everything = [], [], {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, lf, rf, gtf, div, ndisp, rgt in PAIRS:
            left, right = os.path.join(a.data, lf), os.path.join(a.data, rf)
            L, R = gray(left), gray(right)
            gt = ground_truth(a.data, gtf, div)
            mask = nonocc_mask(gt, ground_truth(a.data, rgt, div)) if rgt else None
            results = {
                "sensorkit SGM (5 paths)": sensorkit(a.binary, left, right, ndisp, "sgm", tmp),
                "sensorkit SGM (8 paths)": sensorkit(a.binary, left, right, ndisp, "sgm", tmp, ["--paths", "8"]),
                "OpenCV StereoSGBM": opencv_sgbm(L, R, ndisp),
                "sensorkit BM (SAD 15)": sensorkit(a.binary, left, right, ndisp, "bm", tmp),
                "OpenCV StereoBM (15)": opencv_bm(L, R, ndisp),
            }
            everything[name] = {}
            for method, (d, dt) in results.items():
                s_all = score(d, gt)
                s_no = score(d, gt, mask) if mask is not None else None
                everything[name][method] = {"all": s_all, "nonocc": s_no, "time_s": dt}
                rows.append((name, method, s_all, s_no, dt))
                if name == "motorcycle-2014":
                    depth_rows.append((method, motorcycle_depth(a.data, d, gt)))
    print("| pair | method | bad-1 all | bad-2 all | bad-1 nonocc | bad-2 nonocc | density | bad-2 of valid | time ms |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, method, s, sn, dt in rows:
        no1 = f"{100 * sn['bad1']:.1f}" if sn else "–"
        no2 = f"{100 * sn['bad2']:.1f}" if sn else "–"
        print(f"| {name} | {method} | {100 * s['bad1']:.1f} | {100 * s['bad2']:.1f} | {no1} | {no2} | "
              f"{100 * s['density']:.1f} | {100 * s['bad2_valid']:.1f} | {1e3 * dt:.0f} |")
    wins = sum(everything[n]["sensorkit SGM (5 paths)"]["all"]["bad2"] < everything[n]["OpenCV StereoSGBM"]["all"]["bad2"]
               for n in everything)
    print(f"\nsensorkit SGM (5 paths, defaults) has a lower bad-2 (all pixels) than OpenCV SGBM on {wins} of {len(everything)} pairs")
    print("\nmotorcycle-2014 metric depth (pixels with an estimate and ground truth):\n")
    print("| method | median abs error m | mean rel error | RMSE m | within 1 % | pixels |")
    print("|---|---|---|---|---|---|")
    for method, r in depth_rows:
        print(f"| {method} | {r['median_abs_m']:.4f} | {100 * r['mean_rel']:.2f} % | {r['rmse_m']:.3f} | "
              f"{100 * r['within_1pct']:.1f} % | {r['n']} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"pairs": everything, "motorcycle_depth": dict(depth_rows)}, f, indent=1)


if __name__ == "__main__":
    main()
