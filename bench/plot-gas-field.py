#!/usr/bin/python3
"""Gas velocity and solids fraction in the vertical plane through the axis of a run.

    bench/plot-gas-field.py RUN_DIR [--frames N] [--out FILE.png|FILE.svg]

Reads RUN_DIR/gas.h5 (written by the coupler: fields/velocity [frame, z, y, x, 3],
fields/gas_fraction [frame, z, y, x]; attributes lower, spacing, cells) and plots, averaged
over the last N frames (default 1), the gas speed with velocity arrows (left) and the solids
fraction 1 - eps (right) in the x-z plane through the axis (the mean of the two cell rows
either side of y = 0 when the axis lies on a cell face). Needs h5py and matplotlib
(Debian: python3-h5py python3-matplotlib).
"""
import argparse
import sys

try:
    import h5py
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover - message for a machine without the packages
    sys.exit(f"plot-gas-field: {e}; install python3-h5py python3-matplotlib (apt-get)")


def axis_plane(field, lower, spacing, cells):
    """Slice [z, y, x, ...] at y = 0: the row containing it, or the mean of the two rows
    that share the face at y = 0."""
    y = lower[1] + (np.arange(cells[1]) + 0.5) * spacing[1]
    j = int(np.argmin(np.abs(y)))
    if abs(y[j]) < 0.25 * spacing[1]:
        return field[:, j]
    j0 = j if y[j] < 0 else j - 1
    return 0.5 * (field[:, j0] + field[:, j0 + 1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--frames", type=int, default=1, help="average over the last N frames")
    ap.add_argument("--out", default=None, help="output file (default RUN_DIR/gas-field.png)")
    args = ap.parse_args()
    path = f"{args.run_dir}/gas.h5"
    try:
        f = h5py.File(path, "r", swmr=True)
    except OSError as e:
        sys.exit(f"plot-gas-field: cannot open {path}: {e}")
    with f:
        lower = f.attrs["lower"]
        spacing = f.attrs["spacing"]
        cells = f.attrs["cells"]
        times = f["frames/time"][:]
        if len(times) == 0:
            sys.exit(f"plot-gas-field: {path} has no frames")
        n = max(1, min(args.frames, len(times)))
        vel = f["fields/velocity"][-n:].mean(axis=0)
        eps = f["fields/gas_fraction"][-n:].mean(axis=0)
    u = axis_plane(vel, lower, spacing, cells)  # [z, x, 3]
    phi = 1.0 - axis_plane(eps, lower, spacing, cells)
    speed = np.linalg.norm(u, axis=-1)
    x = (lower[0] + (np.arange(cells[0]) + 0.5) * spacing[0]) * 1e3
    z = (lower[2] + (np.arange(cells[2]) + 0.5) * spacing[2]) * 1e3
    extent = [x[0] - 0.5e3 * spacing[0], x[-1] + 0.5e3 * spacing[0],
              z[0] - 0.5e3 * spacing[2], z[-1] + 0.5e3 * spacing[2]]

    fig, (a0, a1) = plt.subplots(1, 2, figsize=(10, 7), sharey=True)
    im0 = a0.imshow(speed, origin="lower", extent=extent, cmap="viridis", aspect="equal")
    X, Z = np.meshgrid(x, z)
    step = max(1, cells[0] // 24)
    a0.quiver(X[::step, ::step], Z[::step, ::step], u[::step, ::step, 0], u[::step, ::step, 2],
              color="white", scale_units="xy", angles="xy", scale=None, width=0.003)
    fig.colorbar(im0, ax=a0, label="gas speed (m/s, interstitial)")
    a0.set_xlabel("x (mm)")
    a0.set_ylabel("z (mm)")
    a0.set_title("gas velocity, plane y = 0")
    im1 = a1.imshow(phi, origin="lower", extent=extent, cmap="magma", vmin=0.0,
                    vmax=max(0.05, float(phi.max())), aspect="equal")
    fig.colorbar(im1, ax=a1, label="solids fraction 1 - eps")
    a1.set_xlabel("x (mm)")
    a1.set_title("solids fraction")
    span = f"t = {times[-n]:.3f}" + (f"..{times[-1]:.3f}" if n > 1 else "") + " s"
    fig.suptitle(f"{args.run_dir}: {span}")
    out = args.out or f"{args.run_dir}/gas-field.png"
    fig.savefig(out, dpi=110, bbox_inches="tight")
    print(f"plot-gas-field: wrote {out} ({span}, max gas speed {speed.max():.2f} m/s)")


if __name__ == "__main__":
    main()
