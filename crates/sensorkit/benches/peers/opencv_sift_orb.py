#!/usr/bin/env python3
"""OpenCV SIFT and ORB (detect + compute) on the peer's 640x480 images, single thread, as the
SIFT/ORB rows beside benches/vision_keypoints.rs (bench_image_features.py has no SIFT/ORB row).

Run:  python3 crates/sensorkit/benches/peers/opencv_sift_orb.py target/vision-bench
"""
import os
import sys
import time

import cv2
import numpy as np

cv2.setNumThreads(1)
folder = sys.argv[1] if len(sys.argv) > 1 else "target/vision-bench"
for name in ("synthetic-corridor", "skimage-camera-resized"):
    path = os.path.join(folder, name + ".pgm")
    if not os.path.exists(path):
        continue
    img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    for label, det in (("SIFT", cv2.SIFT_create()), ("ORB", cv2.ORB_create())):
        n = len(det.detectAndCompute(img, None)[0])
        times = []
        for _ in range(15 if label == "SIFT" else 50):
            t = time.perf_counter()
            det.detectAndCompute(img, None)
            times.append(time.perf_counter() - t)
        print(f"{name} cv2 {label} detectAndCompute -> {n} kp: median {1e3 * np.median(times):.2f} ms (min {1e3 * min(times):.2f})")
