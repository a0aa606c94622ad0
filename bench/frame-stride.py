#!/usr/bin/env python3
"""How the analysis depends on the output interval: analyse a run, and a copy of it with
only every K-th frame, and print the statistics of both side by side (docs/studies.md,
"Disk": why the studies keep a frame every 0.01 s).

    bench/frame-stride.py RUN_DIR OUT [--stride 2] [--analyze build/bin/wurster-analyze]

OUT gets copy/ (config.resolved.yaml and a particles.h5 of every K-th frame from the
first: id, position, velocity, diameter as the run has them), report-1/ and report-K/
(wurster-analyze analyze of the run and of the copy). Printed: per statistic of class and
set `all`, n and mean of both and the relative change of the mean. The copy is as large as
the run over K; delete OUT when done."""
import argparse
import csv
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np


def strided_copy(run_dir, dest, stride):
    os.makedirs(dest, exist_ok=True)
    shutil.copy(os.path.join(run_dir, "config.resolved.yaml"), dest)
    with h5py.File(os.path.join(run_dir, "particles.h5"), "r", swmr=True) as f, \
            h5py.File(os.path.join(dest, "particles.h5"), "w") as g:
        n = min(len(f["frames/" + k]) for k in ("time", "step", "offset", "count"))
        keep = np.arange(0, n, stride)
        off = f["frames/offset"][:n].astype(np.int64)
        cnt = f["frames/count"][:n].astype(np.int64)
        g["frames/time"] = f["frames/time"][:n][keep]
        g["frames/step"] = f["frames/step"][:n][keep]
        g["frames/count"] = cnt[keep].astype(np.uint64)
        g["frames/offset"] = np.concatenate([[0], np.cumsum(cnt[keep])[:-1]]).astype(np.uint64)
        for name in ("id", "position", "velocity", "diameter", "coating_mass"):
            if "particles/" + name not in f:
                continue
            src = f["particles/" + name]
            dst = g.create_dataset("particles/" + name, shape=(0,) + src.shape[1:],
                                   maxshape=(None,) + src.shape[1:], dtype=src.dtype,
                                   chunks=(65536,) + src.shape[1:])
            rows = 0
            for k in keep:  # a frame at a time: a long run does not fit in memory
                dst.resize(rows + cnt[k], axis=0)
                dst[rows:rows + cnt[k]] = src[off[k]:off[k] + cnt[k]]
                rows += cnt[k]


def analyse(analyze, inp, out):
    r = subprocess.run([analyze, "analyze", inp, "--out", out, "--set", "report.write_cycles=false"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"wurster-analyze failed on {inp}:\n{r.stderr[-2000:]}")
    with open(os.path.join(out, "summary.csv")) as f:
        return {(row["quantity"]): row for row in csv.DictReader(f)
                if row["class"] == "all" and row["set"] == "all"}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("out")
    ap.add_argument("--stride", type=int, default=2)
    ap.add_argument("--analyze", default=os.path.join(here, "..", "build", "bin", "wurster-analyze"))
    a = ap.parse_args()
    if a.stride < 2:
        sys.exit("--stride: give 2 or more")
    copy = os.path.join(a.out, "copy")
    strided_copy(a.run_dir, copy, a.stride)
    full = analyse(a.analyze, a.run_dir, os.path.join(a.out, "report-1"))
    thin = analyse(a.analyze, copy, os.path.join(a.out, f"report-{a.stride}"))
    print(f"{'quantity':40s} {'n':>8s} {'n/' + str(a.stride):>8s} {'mean':>11s} "
          f"{'mean/' + str(a.stride):>11s} change")
    for q, row in full.items():
        other = thin.get(q)
        if other is None or row["n"] in ("", "0"):
            continue
        m1, m2 = float(row["mean"]), float(other["mean"])
        change = f"{(m2 - m1) / m1:+.1%}" if m1 != 0 and np.isfinite(m1) else ""
        print(f"{q:40s} {row['n']:>8s} {other['n']:>8s} {m1:11.5g} {m2:11.5g} {change}")


if __name__ == "__main__":
    main()
