#!/usr/bin/env python3
"""The ablation table of docs/accuracy.md: scripts/eval.py over every fixture with the default method
(heat stages where the faces leave surface open), with `--skip-heat` (no heat stages), with
`--heat-stages always` (on every part) and with `--method paper` (the paper's stage 5), printed
as one Markdown table per family and variant.

    python3 scripts/ablation.py [--bin target/release/shape-terra] [--families a,b] [--variants a,b]

Each cell is precision / recall / F1 / median direction error (degrees) / median height error
(%) / seconds per part. Plain python3, no dependencies; about 10 minutes on 2 cores for every fixture.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
METHODS = (
    ("default", []),
    ("--skip-heat", ["--skip-heat"]),
    ("--heat-stages always", ["--heat-stages", "always"]),
    ("--method paper", ["--method", "paper"]),
)


def run(args, extra):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "rows.json")
        cmd = [sys.executable, os.path.join(HERE, "eval.py"), "--json", out]
        for flag in ("bin", "families", "variants"):
            if getattr(args, flag):
                cmd += ["--" + flag, getattr(args, flag)]
        subprocess.run(cmd + ["--"] + extra, check=True, stdout=subprocess.DEVNULL)
        with open(out) as fh:
            return [r for r in json.load(fh) if "f1" in r]


def cell(r):
    if r is None:
        return "-"
    return "%.3f / %.3f / %.3f / %.2f / %.2f%% / %.3f" % (
        r["precision"], r["recall"], r["f1"], r["dir_med"], 100 * r["h_med"], r["time_s"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="")
    ap.add_argument("--families", default="")
    ap.add_argument("--variants", default="")
    args = ap.parse_args()
    tables = {name: {(r["family"], r["variant"]): r for r in run(args, extra)} for name, extra in METHODS}
    keys = sorted(set().union(*(t.keys() for t in tables.values())), key=lambda k: (k[0] == "ALL", k))
    print("| family | variant | parts | true | " + " | ".join(name for name, _ in METHODS) + " |")
    print("| --- | --- | ---: | ---: |" + " --- |" * len(METHODS))
    for k in keys:
        first = next(t[k] for t in tables.values() if k in t)
        print("| %s | %s | %d | %d | %s |" % (
            k[0], k[1], first["parts"], first["true"],
            " | ".join(cell(tables[name].get(k)) for name, _ in METHODS)))


if __name__ == "__main__":
    main()
