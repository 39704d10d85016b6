#!/usr/bin/env python3
"""Prints the time of the same batch two ways: `shape-terra batch --jobs 2` and the Python
package's Dask batch on a LocalCluster of 2 worker processes (1 thread each), over N fixture
meshes (raw and uniform2 variants, every family, in name order), with --skip-heat and with the
heat stages run on every part (--heat-stages always); and checks that both indexes hold the
same parts.

    python3 scripts/bench_dask.py [--parts 40] [--heat-parts 10]

Needs the package installed (`pip install ./python`) or SHAPE_TERRA_LIB, dask[distributed],
and the built CLI (target/release/shape-terra, or SHAPE_TERRA_CLI).
"""

import argparse
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cli():
    if os.environ.get("SHAPE_TERRA_CLI"):
        return os.environ["SHAPE_TERRA_CLI"]
    target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(REPO, "target")
    return os.path.join(target, "release", "shape-terra")


def meshes(n):
    out = []
    root = os.path.join(REPO, "fixtures")
    for fam in sorted(os.listdir(root)):
        d = os.path.join(root, fam)
        if not os.path.isdir(d):
            continue
        out += [os.path.join(d, f) for f in sorted(os.listdir(d)) if f.endswith((".raw.ply", ".uniform2.ply"))]
    # spread over the families: every k-th
    k = max(1, len(out) // n)
    return out[::k][:n]


def parts(db):
    c = sqlite3.connect(db)
    rows = sorted(c.execute("SELECT path, sha256, status, features FROM parts"))
    c.close()
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--parts", type=int, default=40, help="parts for the --skip-heat runs")
    ap.add_argument("--heat-parts", type=int, default=10, help="parts for the --heat-stages always runs")
    a = ap.parse_args()
    from dask.distributed import Client, LocalCluster

    import shape_terra.dask

    t0 = time.monotonic()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40)
    client = Client(cluster)
    client.run(lambda: __import__("shape_terra").library_version())  # the library opened on each worker
    print("cluster start: %.2f s" % (time.monotonic() - t0))
    runs = [
        ("--skip-heat", a.parts, {"skip_heat": True}, ["--skip-heat"]),
        ("heat always", a.heat_parts, {"heat_stages": "always"}, ["--heat-stages", "always"]),
    ]
    for label, n, extra, flags in runs:
        tmp = tempfile.mkdtemp()
        try:
            folder = os.path.join(tmp, "parts")
            os.makedirs(folder)
            for m in meshes(n):
                shutil.copy(m, os.path.join(folder, os.path.basename(os.path.dirname(m)) + "_" + os.path.basename(m)))
            local_db, dask_db = os.path.join(tmp, "local.sqlite"), os.path.join(tmp, "dask.sqlite")
            t = time.monotonic()
            subprocess.run([cli(), "batch", folder, "--db", local_db, "--jobs", "2", "--threads", "1", "--quiet"] + flags,
                           check=True)
            t_local = time.monotonic() - t
            s = shape_terra.dask.batch(client, [folder], dask_db, quiet=True, **extra)
            same = parts(local_db) == parts(dask_db)
            print("%-11s %3d parts: local --jobs 2 %.2f s (%.2f parts/s), Dask 2 workers %.2f s (%.2f parts/s), "
                  "Dask/local %.2fx, same parts: %s"
                  % (label, len(os.listdir(folder)), t_local, len(os.listdir(folder)) / t_local, s["seconds"],
                     len(os.listdir(folder)) / s["seconds"], s["seconds"] / t_local, same))
            if not same:
                sys.exit(1)
        finally:
            shutil.rmtree(tmp)
    client.close()
    cluster.close()


if __name__ == "__main__":
    main()
