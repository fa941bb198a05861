#!/usr/bin/env python3
"""Solve the benchmark matrices with scipy.linalg.eigh, beside modescope.

Run: cargo run --release --example export_matrices && python3 scripts/eigh_compare.py
Prints the time of eigh (generalised, symmetric) per size and the lowest
frequency, which must equal modescope's to ~1e-9.
"""
import time, math, pathlib
import numpy as np
import scipy.linalg

d = pathlib.Path("target/bench-matrices")
for n in (4, 50, 500):
    M = np.loadtxt(d / f"M_{n}.txt")
    K = np.loadtxt(d / f"K_{n}.txt")
    reps = 3 if n >= 500 else 50
    t = time.perf_counter()
    for _ in range(reps):
        w, v = scipy.linalg.eigh(K, M)
    ms = (time.perf_counter() - t) * 1e3 / reps
    print(f"scipy n_bodies={n} dof={6*n} eigh_ms={ms:.3f} f1_hz={math.sqrt(max(w[0],0))/(2*math.pi):.6f}")
