#!/usr/bin/env python3
"""Writes the two 640x480 images of bench_image_features.py (the synthetic corridor and the
resized scikit-image camera) as PGM files, so that benches/vision_keypoints.rs times sensorkit
on exactly the peer's pixels.

Run:  python3 crates/sensorkit/benches/peers/export_vision_images.py target/vision-bench
"""
import os
import sys

sys.path.insert(0, "/work/shared/bench-peers")
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../../../shared/bench-peers"))
import cv2  # noqa: E402
from _common import real_vga, synthetic_vga  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "target/vision-bench"
os.makedirs(out, exist_ok=True)
cv2.imwrite(os.path.join(out, "synthetic-corridor.pgm"), synthetic_vga())
r = real_vga()
if r is not None:
    cv2.imwrite(os.path.join(out, "skimage-camera-resized.pgm"), r)
print("wrote", out)
