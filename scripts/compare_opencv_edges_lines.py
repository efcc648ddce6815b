#!/usr/bin/env python3
"""Agreement of sensorkit's Canny, HoughLines and HoughLinesP with OpenCV on real images.

Each image is decoded to gray once by OpenCV and written as a lossless PNG, so that both tools
see the same pixels (JPEG decoders differ by a grey level here and there; that difference is
reported separately as "decode"). Then, per image:

- Canny 50/150 (L1 and L2, aperture 3, no blur): the percentage of pixels whose edge label differs;
- HoughLines rho=1, theta=1 deg, threshold 150 on OpenCV's edges: of OpenCV's 10 strongest lines,
  how many have a sensorkit line within 1 px and 1 deg among sensorkit's 10 strongest (and the
  reverse), and how many of all lines are identical (rho, theta, votes, order);
- HoughLinesP threshold 60, minLineLength 30, maxLineGap 5: identical segments (same order).

Run from the project root:
  pip install opencv-python-headless numpy
  cargo build --release -p sensorkit-cli
  python3 scripts/compare_opencv_edges_lines.py [--bin target/release/sensorkit] [--data ../shared/data]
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
    "opencv-samples/building.jpg", "opencv-samples/sudoku.png", "opencv-samples/box.png",
    "opencv-samples/home.jpg", "opencv-samples/blox.jpg", "opencv-samples/chessboard.png",
    "opencv-samples/graf1.png",
    "skimage-images/camera.png", "skimage-images/brick.png", "skimage-images/coins.png",
    "skimage-images/page.png", "skimage-images/text.png", "skimage-images/astronaut.png",
    "skimage-images/moon.png",
    "euroc-mh01-frames/mh01_frame1.png", "euroc-mh01-frames/mh01_frame2.png",
    "kitti-samples/raw_2011_09_26_drive_0035_image00_0000000000.png",
]


def run(bin_, *args):
    out = subprocess.run([bin_, *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out) if out.strip().startswith("{") else out


def near(a, b, rho_tol=1.0, theta_tol=np.deg2rad(1.0)):
    d_theta = abs(a[1] - b[1])
    if abs(a[0] - b[0]) <= rho_tol and d_theta <= theta_tol:
        return True
    # (rho, theta) and (-rho, theta - pi) are the same line.
    return abs(a[0] + b[0]) <= rho_tol and abs(d_theta - np.pi) <= theta_tol


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=None)
    ap.add_argument("--data", default=None)
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    bin_ = a.bin or next((p for p in (os.path.join(root, "target", t, "sensorkit") for t in ("release", "debug"))
                          if os.path.exists(p)), None)
    if bin_ is None:
        sys.exit("no sensorkit binary: cargo build --release -p sensorkit-cli, or pass --bin")
    data = a.data or os.environ.get("SENSORKIT_DATA") or os.path.join(root, "..", "shared", "data")
    if not os.path.isdir(data):
        data = "/work/shared/data"
    cv2.setNumThreads(1)
    print(f"OpenCV {cv2.__version__}, sensorkit {bin_}")
    print(f"{'image':<28} {'size':>9} {'decode%':>8} {'canny L1%':>9} {'canny L2%':>9} "
          f"{'top10 cv->sk':>12} {'top10 sk->cv':>12} {'lines same':>12} {'segs same':>12}")
    tot = {"px": 0, "l1": 0, "l2": 0, "top_a": 0, "top_b": 0, "top_n": 0, "lines": 0, "lines_n": 0,
           "segs": 0, "segs_n": 0}
    with tempfile.TemporaryDirectory() as tmp:
        for rel in IMAGES:
            path = os.path.join(data, rel)
            if not os.path.exists(path):
                print(f"{rel:<28} missing")
                continue
            gray = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
            png = os.path.join(tmp, "in.png")
            cv2.imwrite(png, gray)
            diffs = []
            for l2 in (False, True):
                out = os.path.join(tmp, "e.png")
                run(bin_, "edges", png, "--out", out, *(["--l2"] if l2 else []))
                ours = cv2.imread(out, cv2.IMREAD_GRAYSCALE)
                ref = cv2.Canny(gray, 50, 150, L2gradient=l2)
                diffs.append(int((ours != ref).sum()))
            px = gray.size
            edges = cv2.Canny(gray, 50, 150)
            ref = cv2.HoughLinesWithAccumulator(edges, 1, np.pi / 180, 150)
            ref = [] if ref is None else [tuple(map(float, r)) for r in ref.reshape(-1, 3)]
            got = run(bin_, "image-lines", png, "--threshold", "150")["lines"]
            got = [(l["rho"], l["theta"], float(l["votes"])) for l in got]
            top_ref, top_got = ref[:10], got[:10]
            a_in_b = sum(any(near(r, g) for g in top_got) for r in top_ref)
            b_in_a = sum(any(near(g, r) for r in top_ref) for g in top_got)
            same = sum(1 for r, g in zip(ref, got) if abs(r[0] - g[0]) < 1e-3 and abs(r[1] - g[1]) < 1e-5
                       and r[2] == g[2])
            refp = cv2.HoughLinesP(edges, 1, np.pi / 180, 60, minLineLength=30, maxLineGap=5)
            refp = [] if refp is None else [tuple(int(v) for v in s) for s in refp.reshape(-1, 4)]
            gotp = run(bin_, "image-lines", png, "--probabilistic", "--threshold", "60", "--min-length", "30",
                       "--max-gap", "5")["segments"]
            gotp = [tuple(s["start"] + s["end"]) for s in gotp]
            same_p = sum(1 for r, g in zip(refp, gotp) if r == g)
            # Each tool decoding the original file itself: the Canny labels that then differ.
            ours_raw = os.path.join(tmp, "raw_e.png")
            run(bin_, "edges", path, "--out", ours_raw)
            decode = 100.0 * float(np.mean(cv2.imread(ours_raw, cv2.IMREAD_GRAYSCALE) != edges))
            print(f"{rel.split('/')[-1][:28]:<28} {gray.shape[1]:>4}x{gray.shape[0]:<4} {decode:>8.3f} "
                  f"{100.0 * diffs[0] / px:>9.4f} {100.0 * diffs[1] / px:>9.4f} "
                  f"{a_in_b:>5}/{len(top_ref):<6} {b_in_a:>5}/{len(top_got):<6} {same:>5}/{len(ref):<6} "
                  f"{same_p:>5}/{len(refp):<6}")
            tot["px"] += px
            tot["l1"] += diffs[0]
            tot["l2"] += diffs[1]
            tot["top_a"] += a_in_b
            tot["top_b"] += b_in_a
            tot["top_n"] += len(top_ref)
            tot["lines"] += same
            tot["lines_n"] += len(ref)
            tot["segs"] += same_p
            tot["segs_n"] += len(refp)
    print(f"{'all':<28} {'':>9} {'':>8} {100.0 * tot['l1'] / tot['px']:>9.4f} {100.0 * tot['l2'] / tot['px']:>9.4f} "
          f"{tot['top_a']:>5}/{tot['top_n']:<6} {tot['top_b']:>5}/{tot['top_n']:<6} "
          f"{tot['lines']:>5}/{tot['lines_n']:<6} {tot['segs']:>5}/{tot['segs_n']:<6}")
    print("decode% = Canny label differences when each tool decodes the original file itself "
          "(JPEG decoders and colour-to-gray rounding differ); all other columns use OpenCV's decoded pixels.")


if __name__ == "__main__":
    main()
