#!/usr/bin/env python3
"""The SciPy reference for benches/spectrum.rs: the K smallest eigenpairs of W phi = lambda M phi
with ARPACK shift-invert (scipy.sparse.linalg.eigsh, sigma given), the tool a researcher reaches
for. Reads W.mtx and M.mtx (MatrixMarket) from DIR, writes scipy_values.txt there and prints one
line of key=value figures on stdout:

    seconds=... peak_mib=... nconv=... max_residual=...

Requires: pip install scipy
Usage: bench_scipy.py DIR K SIGMA
"""
import resource
import sys
import time

import numpy as np
import scipy.io
import scipy.sparse.linalg as sla


def main():
    directory, k, sigma = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    w = scipy.io.mmread(f"{directory}/W.mtx").tocsc()
    m = scipy.io.mmread(f"{directory}/M.mtx").tocsc()
    t0 = time.perf_counter()
    values, vectors = sla.eigsh(w, k=k, M=m, sigma=sigma, which="LM", tol=0)
    seconds = time.perf_counter() - t0
    order = np.argsort(values)
    values, vectors = values[order], vectors[:, order]
    # Same relative residual as the Rust side: ||W x - lam M x||_{M^-1} / ((|lam| + 1/area) ||x||_M).
    mass = m.diagonal()
    area = mass.sum()
    r = w @ vectors - (mass[:, None] * vectors) * values[None, :]
    rnorm = np.sqrt((r * r / mass[:, None]).sum(axis=0))
    xnorm = np.sqrt((vectors * vectors * mass[:, None]).sum(axis=0))
    rho = rnorm / ((np.abs(values) + 1.0 / area) * xnorm)
    np.savetxt(f"{directory}/scipy_values.txt", values, fmt="%.17g")
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(
        f"seconds={seconds:.4f} peak_mib={peak_mib:.1f} nconv={len(values)} "
        f"max_residual={rho.max():.3e}"
    )


if __name__ == "__main__":
    main()
