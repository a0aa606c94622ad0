#!/usr/bin/env python3
"""What a run directory writes per output frame and per simulated second, and what a run
of another length would write (docs/studies.md, "Disk"; docs/output.md, output size).

    bench/output-sizes.py RUN_DIR [--seconds 15]

Per file of the run: bytes, frames, bytes per frame and per simulated second (the frame
files grow with their frames; the readers' index and the grid's points are once per run
plus a little per frame), each dataset of particles.h5 and gas.h5 with its stored bytes
per frame, and which of them wurster-analyze reads (analysis/src/run_reader.cpp: the frame
tables, id, position, and velocity, diameter, coating_mass when present; it reads no
gas.h5). Checkpoints: their number and size. The projection for --seconds multiplies the
per-second rates of the frame files (bytes per frame over the time between frames) and
adds the checkpoints the run holds (run.checkpoint_keep of them at most)."""
import argparse
import os
import sys

import h5py

# What wurster-analyze opens in particles.h5 (run_reader.cpp) and what it uses it for.
ANALYSIS_READS = {
    "frames/time": "frame times", "frames/offset": "rows of each frame",
    "frames/count": "rows of each frame", "particles/id": "which pellet",
    "particles/position": "regions, cycles, spray passes, bed surface",
    "particles/velocity": "the velocity map (velocity_field.csv) only",
    "particles/diameter": "size classes, bed surface",
    "particles/coating_mass": "measured growth ratio",
}


def stored(path):
    """{dataset: (stored bytes, shape, dtype, filters)} of an HDF5 file."""
    out = {}
    with h5py.File(path, "r", swmr=True) as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                filters = obj.compression or "-"
                out[name] = (obj.id.get_storage_size(), obj.shape, obj.dtype, filters)
        f.visititems(visit)
    return out


def frames_and_span(path):
    with h5py.File(path, "r", swmr=True) as f:
        t = f["frames/time"][:]
    return len(t), (float(t[-1] - t[0]) if len(t) > 1 else 0.0)


def interval_of(run_dir, stem, n, span):
    """Simulated time between two frames of <stem>.h5: from its frames, or with one frame
    from the run's config (run.output.gas_interval, run.output_interval)."""
    if n > 1:
        return span / (n - 1)
    import yaml
    with open(os.path.join(run_dir, "config.resolved.yaml")) as f:
        run = (yaml.safe_load(f) or {}).get("run", {})
    gas = float(run.get("output", {}).get("gas_interval", 0) or 0)
    return gas if stem == "gas" and gas > 0 else float(run.get("output_interval", 0) or 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--seconds", type=float, default=15.0, help="projection length, s")
    a = ap.parse_args()
    d = a.run_dir
    if not os.path.exists(os.path.join(d, "particles.h5")):
        sys.exit(f"{d}: no particles.h5 (not a run directory)")
    n_p, span = frames_and_span(os.path.join(d, "particles.h5"))
    print(f"{d}: {n_p} particle frames over {span:g} s of simulated time")
    per_second = 0.0
    for stem in ("particles", "gas"):
        h5 = os.path.join(d, stem + ".h5")
        if not os.path.exists(h5):
            continue
        n, s = frames_and_span(h5)
        size = os.path.getsize(h5)
        every = interval_of(d, stem, n, s)
        rate = size / max(n, 1) / every if every > 0 else float("nan")
        per_second += rate if every > 0 else 0.0
        print(f"\n{stem}.h5: {size / 1e6:.2f} MB, {n} frames, {size / max(n, 1) / 1e6:.3f} MB/frame,"
              f" one every {every:g} s: {rate / 1e6:.1f} MB per simulated s")
        for name, (b, shape, dtype, filters) in sorted(stored(h5).items()):
            reads = ANALYSIS_READS.get(name, "not read by the analysis") if stem == "particles" \
                else "not read by the analysis"
            print(f"  {name:28s} {dtype!s:8s} {filters:5s} {b / max(n, 1) / 1e3:9.1f} kB/frame  "
                  f"{reads}")
    for name in ("particles.xdmf.h5", "gas.xdmf.h5", "particles.xmf", "gas.xmf"):
        p = os.path.join(d, name)
        if os.path.exists(p):
            print(f"{name}: {os.path.getsize(p) / 1e6:.2f} MB")
    ck = os.path.join(d, "checkpoints")
    ck_bytes, kept = 0, 0
    if os.path.isdir(ck):
        for c in sorted(os.listdir(ck)):
            b = sum(os.path.getsize(os.path.join(ck, c, f)) for f in os.listdir(os.path.join(ck, c)))
            print(f"checkpoint {c}: {b / 1e6:.1f} MB")
            ck_bytes, kept = ck_bytes + b, kept + 1
    if per_second > 0:
        total = per_second * a.seconds + ck_bytes
        print(f"\n{a.seconds:g} s of this run: {per_second * a.seconds / 1e9:.2f} GB of frames + "
              f"{ck_bytes / 1e9:.2f} GB in {kept} checkpoints = {total / 1e9:.2f} GB "
              f"(the index files add about 6 kB per particle frame)")


if __name__ == "__main__":
    main()
