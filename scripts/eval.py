#!/usr/bin/env python3
"""Evaluate `shape-terra recognize` over the fixtures with known truth.

For every `*.truth.json` under the fixture folder, runs the recognizer on its mesh and matches
reported features to true ones: a match is the same kind with vertex-set IoU >= 0.5 (greedy,
best IoU first). Prints, per family and mesh variant and overall per variant: precision,
recall, F1, direction error in degrees (median, 95th percentile; through holes up to sign),
relative height error (median, 95th percentile), profile accuracy (same shape name among the
matches) and time per part.

When some truth features have blends (fillets, chamfers) or drafted walls, a second table
follows for the family/variant groups that hold them: the true features with blends or a
draft and the recall over them, true blends, reported blends (over all reported features; "-"
when no report gives `blends`), true blends matched on matched features by edge and kind,
the relative blend size error (median), and the absolute draft error in degrees (median, on
matched features where both truth and report give `draft_deg`, straight walls included).

    python3 scripts/eval.py [--fixtures fixtures] [--bin target/release/shape-terra]
                            [--variants uniform2,raw] [--min-f1 0.95] [-- extra recognize flags]

`--variants` takes any variant names found in the truth files (uniform2, raw, noisy, scad,
uniform1, scan); `--variants scan` evaluates the simulated scans (scripts/fixtures/scan.py),
which scripts/test.sh's floor leaves out.

Exit code 1 when --min-f1 is given and the overall F1 of any variant is below it.
Plain python3, no dependencies.
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "fixtures"))
import truth as truthlib  # noqa: E402


def pct(xs, q):
    if not xs:
        return float("nan")
    xs = sorted(xs)
    i = min(len(xs) - 1, max(0, int(math.ceil(q * len(xs))) - 1))
    return xs[i]


def angle_deg(a, b, up_to_sign):
    d = sum(x * y for x, y in zip(a, b))
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    c = d / (na * nb) if na > 0 and nb > 0 else -1.0
    if up_to_sign:
        c = abs(c)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def run_one(binary, mesh, extra):
    t = time.perf_counter()
    p = subprocess.run(
        [binary, "--quiet", "recognize", mesh, "--json", "-"] + extra,
        capture_output=True,
        text=True,
    )
    dt = time.perf_counter() - t
    if p.returncode != 0:
        return None, dt, p.stderr.strip()
    return json.loads(p.stdout), dt, ""


def match(report, truth):
    """Greedy matching; returns list of (true_feature, reported_feature, iou)."""
    pairs = []
    for ti, tf in enumerate(truth["features"]):
        ts = set(tf["vertices"])
        for ri, rf in enumerate(report["features"]):
            if rf["kind"] != tf["kind"]:
                continue
            rs = set(rf["vertices"])
            union = len(ts | rs)
            iou = len(ts & rs) / union if union else 0.0
            if iou >= 0.5:
                pairs.append((iou, ti, ri))
    pairs.sort(reverse=True)
    used_t, used_r, out = set(), set(), []
    for iou, ti, ri in pairs:
        if ti in used_t or ri in used_r:
            continue
        used_t.add(ti)
        used_r.add(ri)
        out.append((truth["features"][ti], report["features"][ri], iou))
    return out


def is_soft(tf):
    """Whether a true feature has blends or drafted walls."""
    return bool(tf.get("blends")) or bool(tf.get("draft_deg"))


def match_blends(true_blends, rep_blends):
    """Pairs (true, reported) of blends on the same edge with the same kind, one to one,
    nearest size first."""
    pairs = []
    for i, tb in enumerate(true_blends):
        for j, rb in enumerate(rep_blends):
            if rb.get("edge") == tb["edge"] and rb.get("kind") == tb["kind"]:
                pairs.append((abs(rb.get("size", 0.0) - tb["size"]), i, j))
    pairs.sort()
    used_t, used_r, out = set(), set(), []
    for _, i, j in pairs:
        if i not in used_t and j not in used_r:
            used_t.add(i)
            used_r.add(j)
            out.append((true_blends[i], rep_blends[j]))
    return out


class Stats:
    def __init__(self):
        self.tp = self.n_true = self.n_rep = 0
        self.dir_err, self.h_err, self.prof = [], [], []
        self.times, self.failures = [], []
        # blends and drafts
        self.soft_true = self.soft_tp = 0
        self.blends_true = self.blends_rep = self.blends_matched = 0
        self.blends_reported = False  # some report gave `blends`
        self.blend_err, self.draft_err = [], []

    def add(self, report, truth, dt):
        self.times.append(dt)
        self.n_true += len(truth["features"])
        self.soft_true += sum(is_soft(tf) for tf in truth["features"])
        self.blends_true += sum(len(tf.get("blends", [])) for tf in truth["features"])
        if report is None:
            return
        self.n_rep += len(report["features"])
        for rf in report["features"]:
            if "blends" in rf:
                self.blends_reported = True
                self.blends_rep += len(rf["blends"] or [])
        for tf, rf, _ in match(report, truth):
            self.tp += 1
            self.dir_err.append(angle_deg(tf["direction"], rf["direction"], tf["through"]))
            self.h_err.append(abs(rf["height"] - tf["height"]) / tf["height"])
            self.prof.append(rf["cross_section"]["shape"] == tf["profile"]["shape"])
            self.soft_tp += is_soft(tf)
            for tb, rb in match_blends(tf.get("blends", []), rf.get("blends") or []):
                self.blends_matched += 1
                self.blend_err.append(abs(rb.get("size", 0.0) - tb["size"]) / tb["size"])
            if tf.get("draft_deg") is not None and rf.get("draft_deg") is not None:
                self.draft_err.append(abs(rf["draft_deg"] - tf["draft_deg"]))

    def row(self):
        p = self.tp / self.n_rep if self.n_rep else 0.0
        r = self.tp / self.n_true if self.n_true else 0.0
        f1 = 2 * p * r / (p + r) if p + r else 0.0
        return {
            "parts": len(self.times),
            "true": self.n_true,
            "reported": self.n_rep,
            "precision": p,
            "recall": r,
            "f1": f1,
            "dir_med": pct(self.dir_err, 0.5),
            "dir_p95": pct(self.dir_err, 0.95),
            "h_med": pct(self.h_err, 0.5),
            "h_p95": pct(self.h_err, 0.95),
            "profile": sum(self.prof) / len(self.prof) if self.prof else float("nan"),
            "time_s": statistics.mean(self.times) if self.times else float("nan"),
        }

    def soft_row(self):
        return {
            "soft_true": self.soft_true,
            "soft_recall": self.soft_tp / self.soft_true if self.soft_true else float("nan"),
            "blends_true": self.blends_true,
            "blends_reported": self.blends_rep if self.blends_reported else None,
            "blends_matched": self.blends_matched,
            "blend_size_rel_med": pct(self.blend_err, 0.5),
            "draft_n": len(self.draft_err),
            "draft_deg_med": pct(self.draft_err, 0.5),
        }


HEADER = (
    f"{'family':<12} {'variant':<9} {'parts':>5} {'true':>5} {'rep':>5} {'P':>6} {'R':>6} "
    f"{'F1':>6} {'dir50':>7} {'dir95':>7} {'h50%':>7} {'h95%':>7} {'prof':>6} {'s/part':>7}"
)


def fmt(family, variant, r):
    return (
        f"{family:<12} {variant:<9} {r['parts']:>5} {r['true']:>5} {r['reported']:>5} "
        f"{r['precision']:>6.3f} {r['recall']:>6.3f} {r['f1']:>6.3f} {r['dir_med']:>7.3f} "
        f"{r['dir_p95']:>7.3f} {100 * r['h_med']:>7.2f} {100 * r['h_p95']:>7.2f} "
        f"{r['profile']:>6.3f} {r['time_s']:>7.3f}"
    )


SOFT_HEADER = (
    f"{'family':<12} {'variant':<9} {'parts':>5} {'softT':>5} {'softR':>6} {'tBl':>5} {'rBl':>5} "
    f"{'mBl':>5} {'bsz50%':>7} {'nDr':>5} {'dr50':>7}"
)


def fmt_soft(family, variant, parts, r):
    rb = "-" if r["blends_reported"] is None else str(r["blends_reported"])
    return (
        f"{family:<12} {variant:<9} {parts:>5} {r['soft_true']:>5} {r['soft_recall']:>6.3f} "
        f"{r['blends_true']:>5} {rb:>5} {r['blends_matched']:>5} "
        f"{100 * r['blend_size_rel_med']:>7.2f} {r['draft_n']:>5} {r['draft_deg_med']:>7.3f}"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fixtures", default=os.path.join(HERE, "..", "fixtures"))
    ap.add_argument("--bin", default=os.path.join(HERE, "..", "target", "release", "shape-terra"))
    ap.add_argument("--variants", default="", help="comma-separated variants to keep (default all)")
    ap.add_argument("--families", default="", help="comma-separated families to keep (default all)")
    ap.add_argument("--min-f1", type=float, default=None)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", default=None, help="also write the table as JSON here")
    ap.add_argument("--verbose", action="store_true", help="print every part's misses")
    ap.add_argument("extra", nargs="*", help="flags passed to recognize (after --)")
    a = ap.parse_args()
    variants = set(filter(None, a.variants.split(",")))
    families = set(filter(None, a.families.split(",")))
    jobs = []
    for root, _, files in os.walk(a.fixtures):
        for name in sorted(files):
            if not name.endswith(".truth.json"):
                continue
            t = truthlib.load_truth(os.path.join(root, name))
            if variants and t["variant"] not in variants:
                continue
            if families and t["family"] not in families:
                continue
            jobs.append((t, os.path.join(root, t["mesh"])))
    jobs.sort(key=lambda j: (j[0]["family"], j[0]["variant"], j[0]["part"]))
    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        results = list(ex.map(lambda j: run_one(a.bin, j[1], a.extra), jobs))
    by = defaultdict(Stats)
    by_variant = defaultdict(Stats)
    total = Stats()
    # Groups (family, variant) with blends or drafts in their truth get the second table.
    soft_groups = {(t["family"], t["variant"]) for t, _ in jobs if any(is_soft(f) for f in t["features"])}
    soft_variant = defaultdict(Stats)
    soft_total = Stats()
    for (t, mesh), (rep, dt, err) in zip(jobs, results):
        if rep is None:
            print(f"FAILED {mesh}: {err}", file=sys.stderr)
        group = (t["family"], t["variant"])
        for s in (by[group], by_variant[t["variant"]], total):
            s.add(rep, t, dt)
        if group in soft_groups:
            for s in (soft_variant[t["variant"]], soft_total):
                s.add(rep, t, dt)
        if a.verbose and rep is not None:
            m = match(rep, t)
            if len(m) != len(t["features"]) or len(m) != len(rep["features"]):
                print(f"  {mesh}: {len(t['features'])} true, {len(rep['features'])} reported, {len(m)} matched")
            for tf, rf, _ in m:
                if rf["cross_section"]["shape"] != tf["profile"]["shape"]:
                    print(f"  {mesh}: feature {tf['id']}: profile {tf['profile']['shape']} reported "
                          f"{rf['cross_section']['shape']} {rf['cross_section'].get('dimensions')}")
                if is_soft(tf) or rf.get("blends") or rf.get("draft_deg"):
                    print(f"  {mesh}: feature {tf['id']}: blends {tf.get('blends')} reported "
                          f"{rf.get('blends')}, draft {tf.get('draft_deg')} reported {rf.get('draft_deg')}")
    print(HEADER)
    table = []
    for (fam, var), s in sorted(by.items()):
        r = s.row()
        table.append({"family": fam, "variant": var, **r})
        print(fmt(fam, var, r))
    print("-" * len(HEADER))
    worst = 1.0
    for var, s in sorted(by_variant.items()):
        r = s.row()
        worst = min(worst, r["f1"])
        table.append({"family": "ALL", "variant": var, **r})
        print(fmt("ALL", var, r))
    r = total.row()
    table.append({"family": "ALL", "variant": "ALL", **r})
    print(fmt("ALL", "ALL", r))
    if soft_groups:
        print()
        print("blends and drafts (groups whose truth has them)")
        print(SOFT_HEADER)
        for row in table:
            if (row["family"], row["variant"]) in soft_groups:
                sr = by[(row["family"], row["variant"])].soft_row()
                row.update(sr)
                print(fmt_soft(row["family"], row["variant"], row["parts"], sr))
        print("-" * len(SOFT_HEADER))
        for var, s in sorted(soft_variant.items()):
            table.append({"family": "SOFT", "variant": var, **s.row(), **s.soft_row()})
            print(fmt_soft("ALL", var, len(s.times), s.soft_row()))
        table.append({"family": "SOFT", "variant": "ALL", **soft_total.row(), **soft_total.soft_row()})
        print(fmt_soft("ALL", "ALL", len(soft_total.times), soft_total.soft_row()))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(table, f, indent=1)
    if a.min_f1 is not None and worst < a.min_f1:
        print(f"F1 {worst:.3f} of some variant is below the floor {a.min_f1}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
