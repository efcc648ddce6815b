#!/usr/bin/env python3
"""The README figure: vertical edges of a EuRoC MH_01 frame as bearings, an SVG over the image.

Runs `sensorkit image-lines --vertical` with EuRoC cam0's intrinsics and distortion, then draws
each edge's supporting run (in the distorted image) and its bearing in degrees.

Run from the project root:  python3 scripts/make_vertical_edges_figure.py [--bin target/release/sensorkit]
Writes docs/figures/vertical_edges_euroc_mh01.svg.
"""
import argparse
import base64
import json
import math
import os
import subprocess

import cv2

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap = argparse.ArgumentParser()
ap.add_argument("--bin", default=os.path.join(root, "target", "debug", "sensorkit"))
ap.add_argument("--data", default=os.environ.get("SENSORKIT_DATA", os.path.join(root, "..", "shared", "data")))
a = ap.parse_args()
image = os.path.join(a.data, "euroc-mh01-frames", "mh01_frame1.png")
out = json.loads(subprocess.run(
    [a.bin, "image-lines", image, "--threshold", "80", "--max", "0", "--vertical",
     "--intrinsics", "458.654,457.296,367.215,248.375",
     "--distortion=-0.28340811,0.07395907,0.00019359,1.76187114e-05,0"],
    check=True, capture_output=True, text=True).stdout)
gray = cv2.imread(image, cv2.IMREAD_GRAYSCALE)
h, w = gray.shape
ok, jpg = cv2.imencode(".jpg", (gray * 0.7).astype("uint8"), [cv2.IMWRITE_JPEG_QUALITY, 70])
href = "data:image/jpeg;base64," + base64.b64encode(jpg.tobytes()).decode()
parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h + 28}" viewBox="0 0 {w} {h + 28}" '
         f'font-family="sans-serif">',
         f'<image href="{href}" x="0" y="0" width="{w}" height="{h}"/>']
for e in out["bearings"]:
    pts = " ".join(f"{x:.1f},{y:.1f}" for x, y in e["polyline"])
    parts.append(f'<polyline points="{pts}" fill="none" stroke="#ff3cc8" stroke-width="2.5"/>')
    x0, y0 = e["polyline"][0]
    parts.append(f'<text x="{x0 + 3:.1f}" y="{max(y0 - 3, 12):.1f}" font-size="10" fill="#ffe000">'
                 f'{math.degrees(e["bearing"]):+.1f}°</text>')
parts.append(f'<text x="6" y="{h + 19}" font-size="13">EuRoC MH_01 cam0: {len(out["bearings"])} vertical edges '
             f'(Canny 50/150, undistorted, Hough ±3°), bearing atan2(cx − u, fx) in degrees, '
             f'σ ≈ {math.degrees(out["bearings"][0]["sigma"]):.2f}° for 1 px</text>')
parts.append("</svg>")
dest = os.path.join(root, "docs", "figures", "vertical_edges_euroc_mh01.svg")
with open(dest, "w") as f:
    f.write("\n".join(parts) + "\n")
print("wrote", dest, len(out["bearings"]), "edges")
