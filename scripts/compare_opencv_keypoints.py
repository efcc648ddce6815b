#!/usr/bin/env python3
"""Agreement of sensorkit's corners and keypoints with OpenCV's on real images.

Runs the sensorkit binary and OpenCV (opencv-python-headless) with the same parameters on the
images of shared/data (opencv-samples, skimage-images) and prints Markdown tables:

1. Harris and Shi-Tomasi (goodFeaturesToTrack) and FAST-9 keypoints: the share of OpenCV's
   keypoints within 1 px of one of ours, and the reverse.
2. Sub-pixel chessboard corners on opencv-samples/stereo-chessboard against the stored
   reference corners (findChessboardCorners + cornerSubPix): our Shi-Tomasi corners refined with
   --subpix, matched to the nearest reference corner.
3. graf1/graf3 under the ground-truth homography: detector repeatability, and SIFT/ORB ratio-test
   matches (correct = within 3 px of the homography), beside OpenCV's.

Images are decoded once by OpenCV (IMREAD_GRAYSCALE) and handed to both as PGM, so that JPEG
decoder differences do not count against the detectors.

Run:  python3 scripts/compare_opencv_keypoints.py [--bin target/release/sensorkit] [--data ../shared/data]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np

IMAGES = [
    "opencv-samples/blox.jpg",
    "opencv-samples/home.jpg",
    "opencv-samples/building.jpg",
    "opencv-samples/box.png",
    "opencv-samples/box_in_scene.png",
    "opencv-samples/sudoku.png",
    "opencv-samples/graf1.png",
    "skimage-images/camera.png",
    "skimage-images/coins.png",
    "skimage-images/astronaut.png",
    "skimage-images/chelsea.png",
    "skimage-images/brick.png",
]


def run_json(binary, args):
    p = subprocess.run([binary] + args, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    return json.loads(p.stdout)


def to_pgm(img, tmp, name):
    path = os.path.join(tmp, name.replace("/", "_") + ".pgm")
    cv2.imwrite(path, img)
    return path


def within(a, b, tol=1.0):
    """Share of points of a with a point of b within tol px."""
    if len(a) == 0:
        return float("nan")
    if len(b) == 0:
        return 0.0
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    hits = 0
    for i in range(0, len(a), 512):
        d2 = ((a[i:i + 512, None, :] - b[None, :, :]) ** 2).sum(-1)
        hits += int((d2.min(1) <= tol * tol + 1e-9).sum())
    return hits / len(a)


def ours_xy(js):
    return [(k["x"], k["y"]) for k in js["keypoints"]]


def agreement(binary, data, tmp):
    rows = []
    fast = cv2.FastFeatureDetector_create(threshold=20, nonmaxSuppression=True,
                                          type=cv2.FAST_FEATURE_DETECTOR_TYPE_9_16)
    for rel in IMAGES:
        path = os.path.join(data, rel)
        if not os.path.exists(path):
            continue
        img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        pgm = to_pgm(img, tmp, rel)
        cv_st = cv2.goodFeaturesToTrack(img, 1000, 0.01, 10, blockSize=3)
        cv_h = cv2.goodFeaturesToTrack(img, 1000, 0.01, 10, blockSize=3, useHarrisDetector=True, k=0.04)
        cv_f = [kp.pt for kp in fast.detect(img)]
        for name, det, cv_pts in (
            ("Shi-Tomasi", "shi-tomasi", [] if cv_st is None else cv_st.reshape(-1, 2)),
            ("Harris", "harris", [] if cv_h is None else cv_h.reshape(-1, 2)),
            ("FAST-9", "fast", cv_f),
        ):
            ours = ours_xy(run_json(binary, ["features", pgm, "--detector", det]))
            rows.append((rel, name, len(cv_pts), len(ours), within(cv_pts, ours), within(ours, cv_pts)))
    print("\n### Corners and FAST keypoints against OpenCV (1 px)\n")
    print("| image | detector | OpenCV | sensorkit | OpenCV's within 1 px of ours | ours within 1 px of OpenCV's |")
    print("|---|---|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {100 * r[4]:.1f}% | {100 * r[5]:.1f}% |")
    worst = min(min(r[4], r[5]) for r in rows) if rows else float("nan")
    print(f"\nWorst share over all rows: {100 * worst:.1f}% (target ≥ 95%).")
    return rows


def chessboard(binary, data, tmp):
    folder = os.path.join(data, "opencv-samples/stereo-chessboard")
    ref_path = os.path.join(folder, "corners_opencv_reference.txt")
    if not os.path.exists(ref_path):
        return
    refs = {}
    for line in open(ref_path):
        if line.startswith("#") or not line.strip():
            continue
        name, _, u, v = line.split()
        refs.setdefault(name, []).append((float(u), float(v)))
    errs_ours, errs_cv, found_ours, found_cv, total = [], [], 0, 0, 0
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.01)
    for name, pts in sorted(refs.items()):
        img = cv2.imread(os.path.join(folder, name), cv2.IMREAD_GRAYSCALE)
        pgm = to_pgm(img, tmp, name)
        ours = np.array(ours_xy(run_json(binary, ["features", pgm, "--detector", "shi-tomasi", "--max", "300",
                                                   "--min-distance", "10", "--subpix", "11"])))
        c = cv2.goodFeaturesToTrack(img, 300, 0.01, 10)
        c = cv2.cornerSubPix(img, c, (11, 11), (-1, -1), crit).reshape(-1, 2)
        for p in pts:
            total += 1
            for arr, errs, key in ((ours, errs_ours, "o"), (c, errs_cv, "c")):
                d = np.sqrt(((arr - np.array(p)) ** 2).sum(1)).min() if len(arr) else 99.0
                if d < 1.0:
                    errs.append(d)
                    if key == "o":
                        found_ours += 1
                    else:
                        found_cv += 1
    print("\n### Sub-pixel chessboard corners (stereo-chessboard, against the stored reference)\n")
    print("Shi-Tomasi corners (max 300, min distance 10) refined on a 23×23 window (half window 11, as the\n"
          "reference's cornerSubPix(11×11)); each reference corner takes the nearest refined corner.\n")
    print("| corners | reference corners found within 1 px | median error px | 95th percentile px |")
    print("|---|---:|---:|---:|")
    for label, errs, found in (("sensorkit", errs_ours, found_ours), ("OpenCV", errs_cv, found_cv)):
        e = np.array(errs) if errs else np.array([np.nan])
        print(f"| {label} | {found}/{total} | {np.median(e):.3f} | {np.percentile(e, 95):.3f} |")


def homography(data):
    fs = cv2.FileStorage(os.path.join(data, "opencv-samples/H1to3p.xml"), cv2.FILE_STORAGE_READ)
    return fs.getNode("H13").mat()


def project(H, pts):
    p = np.c_[np.asarray(pts, np.float64), np.ones(len(pts))] @ H.T
    return p[:, :2] / p[:, 2:3]


def repeatability(H, a, b, shape_b, tol=1.5):
    """Share of a's keypoints (that land inside image b) with one of b's within tol px."""
    if len(a) == 0 or len(b) == 0:
        return float("nan"), 0
    pa = project(H, a)
    inside = (pa[:, 0] >= 0) & (pa[:, 1] >= 0) & (pa[:, 0] < shape_b[1]) & (pa[:, 1] < shape_b[0])
    pa = pa[inside]
    return within(pa, b, tol), int(inside.sum())


def graffiti(binary, data, tmp):
    p1 = os.path.join(data, "opencv-samples/graf1.png")
    p3 = os.path.join(data, "opencv-samples/graf3.png")
    if not (os.path.exists(p1) and os.path.exists(p3)):
        return
    H = homography(data)
    i1 = cv2.imread(p1, cv2.IMREAD_GRAYSCALE)
    i3 = cv2.imread(p3, cv2.IMREAD_GRAYSCALE)
    g1, g3 = to_pgm(i1, tmp, "graf1"), to_pgm(i3, tmp, "graf3")
    print("\n### graf1 → graf3 under the ground-truth homography\n")
    print("Repeatability: share of graf1's keypoints that land inside graf3 and have a graf3 keypoint within 1.5 px.\n")
    print("| detector | sensorkit kp (1 / 3) | sensorkit repeatability | OpenCV kp (1 / 3) | OpenCV repeatability |")
    print("|---|---:|---:|---:|---:|")
    fast = cv2.FastFeatureDetector_create(threshold=20, nonmaxSuppression=True)
    cv_det = {
        "shi-tomasi": lambda im: cv2.goodFeaturesToTrack(im, 1000, 0.01, 10).reshape(-1, 2),
        "harris": lambda im: cv2.goodFeaturesToTrack(im, 1000, 0.01, 10, useHarrisDetector=True, k=0.04).reshape(-1, 2),
        "fast": lambda im: np.array([k.pt for k in fast.detect(im)]),
        "orb": lambda im: np.array([k.pt for k in cv2.ORB_create().detect(im)]),
        "sift": lambda im: np.array([k.pt for k in cv2.SIFT_create().detect(im)]),
    }
    for det, fn in cv_det.items():
        try:
            o1 = ours_xy(run_json(binary, ["features", g1, "--detector", det]))
            o3 = ours_xy(run_json(binary, ["features", g3, "--detector", det]))
            ro, _ = repeatability(H, o1, o3, i3.shape)
            ours = f"| {len(o1)} / {len(o3)} | {100 * ro:.1f}% "
        except RuntimeError as e:
            ours = f"| – | not available ({str(e)[:40]}) "
        c1, c3 = fn(i1), fn(i3)
        rc, _ = repeatability(H, c1, c3, i3.shape)
        print(f"| {det} {ours}| {len(c1)} / {len(c3)} | {100 * rc:.1f}% |")
    print("\nMatching: ratio test 0.75 (brute force; L2 for SIFT, Hamming for ORB); correct = within 3 px of H·a.\n")
    print("| detector | sensorkit matches | sensorkit correct | precision | OpenCV matches | OpenCV correct | precision | ours / OpenCV correct |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for det in ("sift", "orb"):
        if det == "sift":
            f = cv2.SIFT_create()
            norm = cv2.NORM_L2
        else:
            f = cv2.ORB_create()
            norm = cv2.NORM_HAMMING
        k1, d1 = f.detectAndCompute(i1, None)
        k3, d3 = f.detectAndCompute(i3, None)
        knn = cv2.BFMatcher(norm).knnMatch(d1, d3, k=2)
        good = [m for m, n in (x for x in knn if len(x) == 2) if m.distance < 0.75 * n.distance]
        a = np.array([k1[m.queryIdx].pt for m in good])
        b = np.array([k3[m.trainIdx].pt for m in good])
        cv_ok = int((np.sqrt(((project(H, a) - b) ** 2).sum(1)) < 3.0).sum()) if len(good) else 0
        try:
            m = run_json(binary, ["match", g1, g3, "--detector", det, "--ratio", "0.75"])["matches"]
            if m:
                a = np.array([x["a"] for x in m])
                b = np.array([x["b"] for x in m])
                ok = int((np.sqrt(((project(H, a) - b) ** 2).sum(1)) < 3.0).sum())
            else:
                ok = 0
            ours = f"{len(m)} | {ok} | {100 * ok / max(1, len(m)):.1f}% "
            ratio = f"{100 * ok / max(1, cv_ok):.0f}%"
        except RuntimeError as e:
            ours = f"– | – | not available ({str(e)[:30]}) "
            ratio = "–"
        print(f"| {det} | {ours}| {len(good)} | {cv_ok} | {100 * cv_ok / max(1, len(good)):.1f}% | {ratio} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/sensorkit")
    ap.add_argument("--data", default=os.environ.get("SENSORKIT_DATA", "../shared/data"))
    a = ap.parse_args()
    cv2.setNumThreads(1)
    print(f"OpenCV {cv2.__version__}, sensorkit binary {a.bin}, data {a.data}")
    with tempfile.TemporaryDirectory() as tmp:
        agreement(a.bin, a.data, tmp)
        chessboard(a.bin, a.data, tmp)
        graffiti(a.bin, a.data, tmp)


if __name__ == "__main__":
    sys.exit(main())
