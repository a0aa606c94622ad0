#!/usr/bin/python3
"""Compares two folders written by bench/record-outputs.sh: every dataset of every .h5
file and every .csv file bitwise (timings.csv aside: wall times). Prints each difference
and exits 1 if there is any.
Usage: bench/compare-outputs.py A B"""
import os
import sys

import h5py
import numpy as np

a_root, b_root = sys.argv[1], sys.argv[2]
diffs = 0
compared = 0


def note(msg):
    global diffs
    diffs += 1
    print("DIFF", msg)


def h5_items(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
        f.visititems(visit)
    return out


for dirpath, _, files in os.walk(a_root):
    rel = os.path.relpath(dirpath, a_root)
    for fn in sorted(files):
        pa = os.path.join(dirpath, fn)
        pb = os.path.join(b_root, rel, fn)
        if fn == "timings.csv" or "logs" in rel.split(os.sep) or "checkpoint" in rel:
            continue
        if not (fn.endswith(".h5") or fn.endswith(".csv")):
            continue
        if not os.path.exists(pb):
            note(f"{pb} missing")
            continue
        compared += 1
        if fn.endswith(".csv"):
            if open(pa, "rb").read() != open(pb, "rb").read():
                note(f"{os.path.join(rel, fn)} differs")
            continue
        da, db = h5_items(pa), h5_items(pb)
        if set(da) != set(db):
            note(f"{os.path.join(rel, fn)}: datasets {sorted(set(da) ^ set(db))}")
        for k in sorted(set(da) & set(db)):
            x, y = np.asarray(da[k]), np.asarray(db[k])
            if x.shape != y.shape or x.dtype != y.dtype or x.tobytes() != y.tobytes():
                extra = ""
                if x.shape == y.shape and np.issubdtype(x.dtype, np.floating):
                    extra = f" max |diff| {np.max(np.abs(x - y))}"
                note(f"{os.path.join(rel, fn)}:{k}{extra}")
print(f"{compared} files compared, {diffs} differences")
sys.exit(1 if diffs or compared == 0 else 0)
