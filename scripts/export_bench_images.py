#!/usr/bin/env python3
"""Writes the two 640x480 images of ../shared/bench-peers/bench_image_features.py as PGM files,
so that the Rust bench `vision_edges` times the same pixels as the OpenCV peer.

Run from the project root:  python3 scripts/export_bench_images.py [OUT_DIR]   (default target/bench-images)
"""
import os
import sys

os.environ.setdefault("BENCH_COLD_MALLOC", "1")  # no re-exec in _common
here = os.path.dirname(os.path.abspath(__file__))
peers = os.path.join(here, "..", "..", "shared", "bench-peers")
if not os.path.isdir(peers):
    peers = "/work/shared/bench-peers"
sys.path.insert(0, peers)
import cv2  # noqa: E402
from _common import real_vga, synthetic_vga  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("target", "bench-images")
os.makedirs(out, exist_ok=True)
cv2.imwrite(os.path.join(out, "synthetic_vga.pgm"), synthetic_vga())
r = real_vga()
if r is None:
    print("scikit-image is missing: no real image written (pip install scikit-image)")
else:
    cv2.imwrite(os.path.join(out, "camera_vga.pgm"), r)
print("wrote", out)
