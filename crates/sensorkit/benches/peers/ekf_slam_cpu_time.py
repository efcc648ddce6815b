#!/usr/bin/env python3
"""CPU time per EKF-SLAM step (1 predict + 10 sequential rank-2 updates, the peer's "full step
sparse", P copy included as in the peer) of the numpy peer `bench_ekf_slam.py`, single BLAS
thread, with the thread's CPU time (`time.thread_time`): on a loaded shared machine CPU time is
steadier than wall time. The peer's own functions and states are imported, not copied.

Run:  python3 crates/sensorkit/benches/peers/ekf_slam_cpu_time.py ../shared/bench-peers [rounds]
"""
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "../shared/bench-peers"))
import numpy as np  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

import bench_ekf_slam as peer  # noqa: E402

rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 9
threadpool_limits(1)
u = np.array([0.1, 0.0, 0.01])
rng = np.random.default_rng(1)
for n_landmarks in (50, 200, 800):
    x0, p0 = peer.make_state(n_landmarks)
    ids = rng.integers(0, n_landmarks, 10)
    zs = [peer.obs_model(x0, int(i))[0] + rng.normal(0, [0.05, 0.017]) for i in ids]

    def step():
        x, p = peer.predict_sparse(x0.copy(), p0.copy(), u)
        for i, z in zip(ids, zs):
            x, p = peer.update_sparse(x, p, int(i), z)

    calls = max(3, int(2000 / n_landmarks))
    step()
    cpu, wall = [], []
    for _ in range(rounds):
        t, w = time.thread_time(), time.perf_counter()
        for _ in range(calls):
            step()
        cpu.append((time.thread_time() - t) / calls)
        wall.append((time.perf_counter() - w) / calls)
    print(f"N = {n_landmarks:4d}: CPU median {1e3 * statistics.median(cpu):8.3f} ms per step "
          f"(min {1e3 * min(cpu):.3f}), wall median {1e3 * statistics.median(wall):8.3f} ms, {rounds} x {calls} steps")
