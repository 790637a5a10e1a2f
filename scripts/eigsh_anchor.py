#!/usr/bin/env python3
"""SciPy anchor for fe-prep's sparse eigen path (issue 6).

Reads K.mtx and M.mtx written by `fe-prep --export DIR`, solves the same free-free problem
with scipy.sparse.linalg.eigsh in shift-invert mode (sigma = -(2 pi 1 Hz)^2, the shift
fe-prep uses), drops the six rigid-body modes, and prints one JSON line: the wall time of
the factorization + Lanczos (matrix reading excluded), the elastic frequencies and the
peak memory. Usage: eigsh_anchor.py DIR N_MODES
"""
import json
import math
import resource
import sys
import time

import numpy as np
import scipy.io
import scipy.sparse.linalg as sla


def main():
    d, nm = sys.argv[1], int(sys.argv[2])
    K = scipy.io.mmread(f"{d}/K.mtx").tocsc()
    M = scipy.io.mmread(f"{d}/M.mtx").tocsc()
    sigma = -(2 * math.pi) ** 2
    t0 = time.perf_counter()
    vals, _ = sla.eigsh(K, k=nm + 6, M=M, sigma=sigma, which="LM", tol=1e-10)
    wall = time.perf_counter() - t0
    vals = np.sort(vals)
    elastic = vals[6:]
    hz = [math.sqrt(max(v, 0.0)) / (2 * math.pi) for v in elastic]
    print(json.dumps({
        "dof": K.shape[0],
        "modes": nm,
        "eigsh_ms": wall * 1e3,
        "frequencies_hz": hz,
        "rigid_hz": [math.copysign(math.sqrt(abs(v)), v) / (2 * math.pi) for v in vals[:6]],
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "scipy": __import__("scipy").__version__,
    }))


if __name__ == "__main__":
    main()
