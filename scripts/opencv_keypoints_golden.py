#!/usr/bin/env python3
"""Writes OpenCV's corners and FAST keypoints on the top-left 160x112 of opencv-samples/box.png (a lossless PNG, so that
both sides see the same pixels) as the golden file of the Rust test
`tests/corners_and_fast_agree_with_opencv.rs`.

Run:  python3 scripts/opencv_keypoints_golden.py [DATA_DIR] [OUT.json]
(or SENSORKIT_REGENERATE_GOLDEN=1 cargo test -p sensorkit --test corners_and_fast_agree_with_opencv)
"""
import json
import os
import sys

import cv2

data = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SENSORKIT_DATA", "../shared/data")
out = sys.argv[2] if len(sys.argv) > 2 else "crates/sensorkit/tests/data/opencv_keypoints_box.json"
# The top-left 160 x 112 crop keeps the file at a few KB.
img = cv2.imread(os.path.join(data, "opencv-samples/box.png"), cv2.IMREAD_GRAYSCALE)[:112, :160].copy()
fast = cv2.FastFeatureDetector_create(threshold=20, nonmaxSuppression=True, type=cv2.FAST_FEATURE_DETECTOR_TYPE_9_16)
st = cv2.goodFeaturesToTrack(img, 1000, 0.01, 10, blockSize=3).reshape(-1, 2)
ha = cv2.goodFeaturesToTrack(img, 1000, 0.01, 10, blockSize=3, useHarrisDetector=True, k=0.04).reshape(-1, 2)
doc = {
    "source": f"OpenCV {cv2.__version__} on the top-left {img.shape[1]}x{img.shape[0]} of opencv-samples/box.png",
    "fast9_t20_nms": [[int(k.pt[0]), int(k.pt[1]), int(k.response)] for k in fast.detect(img)],
    "shi_tomasi_1000_0.01_10": [[round(float(x), 2), round(float(y), 2)] for x, y in st],
    "harris_1000_0.01_10_k0.04": [[round(float(x), 2), round(float(y), 2)] for x, y in ha],
}
with open(out, "w") as f:
    json.dump(doc, f, separators=(",", ":"))
print("wrote", out, os.path.getsize(out), "bytes")
