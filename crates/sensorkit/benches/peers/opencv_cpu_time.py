#!/usr/bin/env python3
"""CPU time per call (process_time) of OpenCV's FAST, Canny, HoughLines(P), ORB and SIFT on the peer's 640x480
images, single thread: on a loaded shared machine CPU time is steadier than wall time. The call
counts match `examples/kernel_timing.rs` (2 warm-up calls, then 51 / 51 / 21 / 7 timed calls).

Run:  python3 crates/sensorkit/benches/peers/opencv_cpu_time.py target/vision-bench [hough] [fast] [sift] ...
"""
import os
import sys
import time

import cv2
import numpy as np

cv2.setNumThreads(1)
folder = sys.argv[1] if len(sys.argv) > 1 else "target/vision-bench"
only = [k.lower() for k in sys.argv[2:]]  # e.g. `hough fast sift`: only those kernels
fast_nms = cv2.FastFeatureDetector_create(20, True)
fast_all = cv2.FastFeatureDetector_create(20, False)
orb, sift = cv2.ORB_create(), cv2.SIFT_create()
work = [
    ("FAST-9 t 20 nonmax", 51, lambda img: fast_nms.detect(img)),
    ("FAST-9 t 20 no-nonmax", 51, lambda img: fast_all.detect(img)),
    ("ORB 500 detect+describe", 21, lambda img: orb.detectAndCompute(img, None)),
    ("SIFT detect+describe", 7, lambda img: sift.detectAndCompute(img, None)),
    ("Canny 50/150 L1", 51, lambda img: cv2.Canny(img, 50, 150, apertureSize=3, L2gradient=False)),
    ("Canny 50/150 L2", 51, lambda img: cv2.Canny(img, 50, 150, apertureSize=3, L2gradient=True)),
    # On Canny 50/150's edges (computed once per image, as bench_image_features.py does).
    ("HoughLines rho 1 theta 1deg thr 120", 51, lambda e: cv2.HoughLines(e, 1, np.pi / 180, 120)),
    ("HoughLinesP thr 60 len 30 gap 5", 51,
     lambda e: cv2.HoughLinesP(e, 1, np.pi / 180, 60, minLineLength=30, maxLineGap=5)),
]
for name in ("synthetic-corridor", "skimage-camera-resized"):
    path = os.path.join(folder, name + ".pgm")
    if not os.path.exists(path):
        continue
    img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    print(f"image: {name}")
    edges = cv2.Canny(img, 50, 150)
    for label, n, f in work:
        if only and not any(label.lower().startswith(k) for k in only):
            continue
        arg = edges if label.startswith("Hough") else img
        f(arg)
        f(arg)
        t = time.process_time()
        for _ in range(n):
            f(arg)
        print(f"  {label:<40} CPU {1e3 * (time.process_time() - t) / n:9.3f} ms per call")
