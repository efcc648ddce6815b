#!/usr/bin/env python3
"""CPU time per frame (process_time) of OpenCV StereoBM and StereoSGBM (SGBM and HH modes) on
the peer's 640x480 random-dot pair, single thread, with the settings of bench_stereo.py; writes
the pair as PGM so that `examples/kernel_timing.rs stereo` times sensorkit on the same images.

Run:  python3 crates/sensorkit/benches/peers/opencv_stereo_cpu_time.py ../shared/bench-peers target/vision-bench
"""
import os
import sys
import time

sys.path.insert(0, sys.argv[1] if len(sys.argv) > 1 else "../shared/bench-peers")
from _common import stereo_pair  # noqa: E402  (re-executes with warm-malloc settings)
import cv2  # noqa: E402

cv2.setNumThreads(1)
out = sys.argv[2] if len(sys.argv) > 2 else "target/vision-bench"
os.makedirs(out, exist_ok=True)
left, right, _ = stereo_pair()
cv2.imwrite(os.path.join(out, "stereo-left.pgm"), left)
cv2.imwrite(os.path.join(out, "stereo-right.pgm"), right)
bs = 5
sgbm = {
    mode: cv2.StereoSGBM_create(minDisparity=0, numDisparities=64, blockSize=bs, P1=8 * bs * bs, P2=32 * bs * bs,
                                uniquenessRatio=10, speckleWindowSize=0, mode=mode)
    for mode in (cv2.STEREO_SGBM_MODE_SGBM, cv2.STEREO_SGBM_MODE_HH)
}
work = [
    ("StereoBM 64 block 15", 21, cv2.StereoBM_create(numDisparities=64, blockSize=15)),
    ("StereoSGBM MODE_SGBM", 11, sgbm[cv2.STEREO_SGBM_MODE_SGBM]),
    ("StereoSGBM MODE_HH", 7, sgbm[cv2.STEREO_SGBM_MODE_HH]),
]
for label, n, matcher in work:
    matcher.compute(left, right)
    matcher.compute(left, right)
    t = time.process_time()
    for _ in range(n):
        matcher.compute(left, right)
    print(f"  {label:<40} CPU {1e3 * (time.process_time() - t) / n:9.3f} ms per call")
