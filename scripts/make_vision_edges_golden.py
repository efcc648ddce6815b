#!/usr/bin/env python3
"""Regenerates the OpenCV golden files of crates/sensorkit/tests/vision_edges_match_opencv_golden_files.rs.

Input: a 160x120 crop of opencv-samples/building.jpg (decoded to gray by OpenCV), saved as PNG.
Golden outputs (OpenCV): Canny 50/150 L1 and L2 edge maps (PNG), HoughLines (rho 1, theta 1 deg,
threshold 40) and HoughLinesP (threshold 30, minLineLength 20, maxLineGap 4) as JSON.

Run from the project root:  python3 scripts/make_vision_edges_golden.py [DATA_DIR]
(or SENSORKIT_REGEN_GOLDEN=1 cargo test -p sensorkit --test vision_edges_match_opencv_golden_files)
"""
import json
import os
import sys

import cv2
import numpy as np

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
data = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SENSORKIT_DATA", os.path.join(root, "..", "shared", "data"))
out = os.path.join(root, "crates", "sensorkit", "tests", "data")
os.makedirs(out, exist_ok=True)
gray = cv2.imread(os.path.join(data, "opencv-samples", "building.jpg"), cv2.IMREAD_GRAYSCALE)
crop = np.ascontiguousarray(gray[200:320, 300:460])
cv2.imwrite(os.path.join(out, "building_crop.png"), crop)
cv2.imwrite(os.path.join(out, "building_crop_canny_l1.png"), cv2.Canny(crop, 50, 150))
cv2.imwrite(os.path.join(out, "building_crop_canny_l2.png"), cv2.Canny(crop, 50, 150, L2gradient=True))
edges = cv2.Canny(crop, 50, 150)
lines = cv2.HoughLinesWithAccumulator(edges, 1, np.pi / 180, 40)
lines = [] if lines is None else [[float(v) for v in l] for l in lines.reshape(-1, 3)]
segs = cv2.HoughLinesP(edges, 1, np.pi / 180, 30, minLineLength=20, maxLineGap=4)
segs = [] if segs is None else [[int(v) for v in s] for s in segs.reshape(-1, 4)]
with open(os.path.join(out, "building_crop_hough.json"), "w") as f:
    json.dump({"opencv": cv2.__version__, "lines": lines, "segments": segs}, f)
print("wrote", out, len(lines), "lines", len(segs), "segments")
