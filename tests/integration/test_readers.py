"""A fresh quickstart's particles.xmf and gas.xmf open in the readers users have (issue 18
item 1): ParaView 5.11 (pvpython, no display) with the reader it picks itself (Xdmf3) and
with its legacy XDMF reader, and meshio's XDMF time-series reader. For the first and the
last frame each must show what the run files hold (read with h5py, as a user would): the
frame times, the particle count, the gas grid's points and cells, every array by name and
its values (meshio) or each component's range (ParaView), exactly: the readers read the
same doubles, so nothing may differ. The gas cell data include "blocked", which must mark
solid cells of the vessel (some, not all) in which the gas velocity is zero.

Missing pvpython (Debian paraview, python3-paraview) or meshio (python3-meshio) fails
the test: scripts/install-deps.sh installs them.

A second run sets the run.output options (two optional arrays, no particle velocity,
single precision, gzip, gas frames every second particle frame): its files hold exactly
those arrays, as float32 and compressed, gas.h5 the frames at 0, 0.02, ... s only, and
they open the same way.

Usage: test_readers.py [END_TIME] (default 0.03 s: 30 coupling steps, 4 output frames)."""
import json
import os
import shutil
import subprocess
import sys
import time

import h5py
import meshio
import numpy as np

import harness as h

end_time = float(sys.argv[1]) if len(sys.argv) > 1 else 0.03
t_start = time.monotonic()
pvpython = shutil.which("pvpython")
if pvpython is None:
    h.fail("pvpython not found: install Debian's paraview and python3-paraview "
           "(scripts/install-deps.sh)")
pv_script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "pv_read.py")


def paraview(path, which):
    r = subprocess.run([pvpython, "--force-offscreen-rendering", pv_script, path, which],
                       capture_output=True, text=True, timeout=180)
    lines = [line for line in r.stdout.splitlines() if line.startswith("PV_READ ")]
    if r.returncode != 0 or not lines:
        print(r.stdout[-2000:], r.stderr[-2000:])
        h.fail(f"pvpython could not read {path} with the {which} reader (exit {r.returncode})")
    return json.loads(lines[-1][len("PV_READ "):])


def ranges(a):
    a = np.asarray(a).reshape(len(a), -1)
    return [[float(a[:, c].min()), float(a[:, c].max())] for c in range(a.shape[1])]


def check_run(name, sets, pv_readers, gas_every=1):
    """Runs the quickstart with `sets` and opens it with ParaView's `pv_readers` and meshio;
    `gas_every`: gas.h5 holds every gas_every-th particle frame (run.output.gas_interval).
    Returns the run directory."""
    run_dir = os.path.join(h.tmpdir("readers"), name)
    p = h.start_run(h.config("default.yaml"), run_dir, f"run.end_time={end_time}", *sets)
    log, _ = p.communicate(timeout=300)
    print(log[-1500:])
    h.check(p.returncode == 0, f"{name}: the quickstart run exited 0")
    particles_xmf = os.path.join(run_dir, "particles.xmf")
    gas_xmf = os.path.join(run_dir, "gas.xmf")

    # What the run files hold.
    with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f:
        p_times = f["frames/time"][:]
        counts = f["frames/count"][:]
        offsets = f["frames/offset"][:]
        columns = {n: f["particles"][n][:] for n in f["particles"]}
    with h5py.File(os.path.join(run_dir, "gas.h5"), "r") as f:
        g_times = f["frames/time"][:]
        nx, ny, nz = (int(c) for c in f.attrs["cells"])
        fields = {n: f["fields"][n][:] for n in f["fields"]}
        blocked = f["blocked"][:].reshape(-1)
    frames = len(p_times)
    gas_frames = len(g_times)
    h.check(frames == round(end_time / 0.01) + 1,
            f"{name}: {frames} particle frames, one per 0.01 s plus the first")
    h.check(list(g_times) == list(p_times[::gas_every]),
            f"{name}: {gas_frames} gas frames at {list(g_times)} s: from the first, every "
            f"{gas_every} particle frame(s)")
    ncell = nx * ny * nz
    npoint = (nx + 1) * (ny + 1) * (nz + 1)
    first, last = 0, frames - 1
    gas_last = gas_frames - 1

    def particle_frame(k):
        rows = slice(int(offsets[k]), int(offsets[k] + counts[k]))
        return {n: col[rows] for n, col in columns.items()}

    def gas_frame(k):
        d = {n: v[k].reshape(ncell, -1).squeeze() for n, v in fields.items()}
        d["blocked"] = blocked
        return d

    n_blocked = int(blocked.sum())
    h.check(0 < n_blocked < ncell,
            f"{name}: {n_blocked} of {ncell} gas cells are blocked (the vessel's solid)")

    def check_steps(label, seen, truth, points, cells, kind, end=last):
        for step, k in zip(seen["steps"], (first, end)):
            want = truth(k)
            h.check(step["points"] == points(k) and step["cells"] == cells(k),
                    f"{label} frame {k}: {step['points']} points, {step['cells']} cells")
            got = step[kind]
            h.check(sorted(got) == sorted(want), f"{label} frame {k}: arrays {sorted(got)}")
            for n, values in want.items():
                h.check(got[n] == ranges(values),
                        f"{label} frame {k}: {n} ranges {got[n]} as in the run file")

    for which in pv_readers:
        seen = paraview(particles_xmf, which)
        label = f"{name}: ParaView {seen['reader']} particles.xmf"
        if which == "default":
            h.check(seen["reader"].startswith("Xdmf3Reader"),
                    f"{name}: ParaView opens .xmf with Xdmf3 ({seen['reader']})")
        h.check(seen["times"] == list(p_times), f"{label}: the {frames} frame times")
        check_steps(label, seen, particle_frame, lambda k: int(counts[k]),
                    lambda k: int(counts[k]), "point_arrays")
        seen = paraview(gas_xmf, which)
        label = f"{name}: ParaView {seen['reader']} gas.xmf"
        h.check(seen["times"] == list(g_times), f"{label}: the {gas_frames} frame times")
        check_steps(label, seen, gas_frame, lambda k: npoint, lambda k: ncell, "cell_arrays",
                    gas_last)

    with meshio.xdmf.TimeSeriesReader(particles_xmf) as r:
        points, cells = r.read_points_cells()
        label = f"{name}: meshio particles.xmf"
        h.check(np.array_equal(points, particle_frame(0)["position"]),
                f"{label}: {len(points)} points, the first frame's positions")
        h.check(len(cells) == 1 and cells[0].type == "vertex" and len(cells[0].data) == counts[0],
                f"{label}: one vertex per particle")
        h.check(r.num_steps == frames, f"{label}: {r.num_steps} steps")
        for k in (first, last):
            t, point_data, cell_data = r.read_data(k)
            want = particle_frame(k)
            h.check(t == p_times[k] and sorted(point_data) == sorted(want),
                    f"{label} frame {k}: t = {t}, arrays {sorted(point_data)}")
            for n, values in want.items():
                h.check(np.array_equal(point_data[n], values),
                        f"{label} frame {k}: {n} {point_data[n].dtype} {point_data[n].shape} as "
                        "in the run file")

    with meshio.xdmf.TimeSeriesReader(gas_xmf) as r:
        points, cells = r.read_points_cells()
        label = f"{name}: meshio gas.xmf"
        h.check(points.shape == (npoint, 3) and len(cells) == 1 and cells[0].type == "hexahedron"
                and len(cells[0].data) == ncell,
                f"{label}: {len(points)} points, {len(cells[0].data)} hexahedra")
        # The cell (i, j, k) of the fields is the hexahedron whose first corner is (i, j, k):
        # cell 1 lies one cell width in x beyond cell 0.
        centre = points[cells[0].data].mean(axis=1)
        h.check(np.allclose(centre[1] - centre[0], [(points[1] - points[0])[0], 0, 0]),
                f"{label}: cells in the fields' order, x fastest")
        h.check(r.num_steps == gas_frames, f"{label}: {r.num_steps} steps")
        for k in (first, gas_last):
            t, point_data, cell_data = r.read_data(k)
            want = gas_frame(k)
            h.check(t == g_times[k] and sorted(cell_data) == sorted(want),
                    f"{label} frame {k}: t = {t}, cell arrays {sorted(cell_data)}")
            for n, values in want.items():
                h.check(np.array_equal(cell_data[n][0], values),
                        f"{label} frame {k}: {n} {cell_data[n][0].dtype} {cell_data[n][0].shape} "
                        "as in the run file")
            solid = cell_data["blocked"][0] == 1
            if "velocity" in cell_data:
                h.check(np.all(cell_data["velocity"][0][solid] == 0.0),
                        f"{label} frame {k}: no gas velocity in the {int(solid.sum())} blocked "
                        "cells")
    return run_dir


# The quickstart as it ships, in both of ParaView's XDMF readers and meshio.
check_run("defaults", [], ("default", "legacy"))

# The run.output options: two optional arrays, no particle velocity, single precision, gzip
# level 4, gas every 0.02 s. The files hold what was asked for, and the readers open them
# the same way.
run_dir = check_run("options", ["run.output.fields=particles.coating_mass, gas.velocity",
                                 "run.output.particle_velocity=false",
                                 "run.output.precision=single", "run.output.compression=4",
                                 "run.output.gas_interval=0.02"],
                    ("default",), gas_every=2)
with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f:
    h.check(sorted(f["particles"]) == ["coating_mass", "diameter", "id", "position"],
            f"options: particles.h5 holds {sorted(f['particles'])}")
    h.check(all(f["particles"][n].dtype == np.float32 for n in
                ("position", "diameter", "coating_mass"))
            and f["particles/id"].dtype == np.uint64 and f["frames/time"].dtype == np.float64,
            "options: float32 particle arrays, uint64 ids, float64 times")
    h.check(all(f["particles"][n].compression == "gzip" and f["particles"][n].shuffle
                for n in f["particles"]), "options: every particle array shuffled and gzipped")
with h5py.File(os.path.join(run_dir, "gas.h5"), "r") as f:
    h.check(sorted(f["fields"]) == ["velocity"] and f["fields/velocity"].dtype == np.float32
            and f["fields/velocity"].compression == "gzip",
            "options: gas.h5 holds velocity only, float32, gzipped")

print(f"test_readers: {time.monotonic() - t_start:.1f} s in all")
