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
out = h.tmpdir("readers")
run_dir = os.path.join(out, "run")
p = h.start_run(h.config("default.yaml"), run_dir, f"run.end_time={end_time}")
log, _ = p.communicate(timeout=300)
print(log[-1500:])
h.check(p.returncode == 0, "the quickstart run exited 0")
particles_xmf = os.path.join(run_dir, "particles.xmf")
gas_xmf = os.path.join(run_dir, "gas.xmf")

# What the run files hold.
with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f:
    p_times = f["frames/time"][:]
    counts = f["frames/count"][:]
    offsets = f["frames/offset"][:]
    columns = {name: f["particles"][name][:] for name in f["particles"]}
with h5py.File(os.path.join(run_dir, "gas.h5"), "r") as f:
    g_times = f["frames/time"][:]
    nx, ny, nz = (int(c) for c in f.attrs["cells"])
    fields = {name: f["fields"][name][:] for name in f["fields"]}
    blocked = f["blocked"][:].reshape(-1)
frames = len(p_times)
h.check(frames == round(end_time / 0.01) + 1 and len(g_times) == frames,
        f"{frames} particle and {len(g_times)} gas frames, one per 0.01 s plus the first")
ncell = nx * ny * nz
npoint = (nx + 1) * (ny + 1) * (nz + 1)
first, last = 0, frames - 1


def particle_frame(k):
    rows = slice(int(offsets[k]), int(offsets[k] + counts[k]))
    return {name: col[rows] for name, col in columns.items()}


def gas_frame(k):
    d = {name: v[k].reshape(ncell, -1).squeeze() for name, v in fields.items()}
    d["blocked"] = blocked
    return d


def ranges(a):
    a = np.asarray(a).reshape(len(a), -1)
    return [[float(a[:, c].min()), float(a[:, c].max())] for c in range(a.shape[1])]


n_blocked = int(blocked.sum())
h.check(0 < n_blocked < ncell, f"{n_blocked} of {ncell} gas cells are blocked (the vessel's solid)")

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


def check_steps(label, seen, truth, points, cells, kind):
    for step, k in zip(seen["steps"], (first, last)):
        want = truth(k)
        h.check(step["points"] == points(k) and step["cells"] == cells(k),
                f"{label} frame {k}: {step['points']} points, {step['cells']} cells")
        got = step[kind]
        h.check(sorted(got) == sorted(want), f"{label} frame {k}: arrays {sorted(got)}")
        for name, values in want.items():
            h.check(got[name] == ranges(values),
                    f"{label} frame {k}: {name} ranges {got[name]} as in the run file")


for which in ("default", "legacy"):
    seen = paraview(particles_xmf, which)
    label = f"ParaView {seen['reader']} particles.xmf"
    if which == "default":
        h.check(seen["reader"].startswith("Xdmf3Reader"), f"ParaView opens .xmf with Xdmf3 "
                f"({seen['reader']})")
    h.check(seen["times"] == list(p_times), f"{label}: the {frames} frame times")
    check_steps(label, seen, particle_frame, lambda k: int(counts[k]), lambda k: int(counts[k]),
                "point_arrays")
    seen = paraview(gas_xmf, which)
    label = f"ParaView {seen['reader']} gas.xmf"
    h.check(seen["times"] == list(g_times), f"{label}: the {frames} frame times")
    check_steps(label, seen, gas_frame, lambda k: npoint, lambda k: ncell, "cell_arrays")

with meshio.xdmf.TimeSeriesReader(particles_xmf) as r:
    points, cells = r.read_points_cells()
    h.check(np.array_equal(points, particle_frame(0)["position"]),
            f"meshio particles.xmf: {len(points)} points, the first frame's positions")
    h.check(len(cells) == 1 and cells[0].type == "vertex" and len(cells[0].data) == counts[0],
            "meshio particles.xmf: one vertex per particle")
    h.check(r.num_steps == frames, f"meshio particles.xmf: {r.num_steps} steps")
    for k in (first, last):
        t, point_data, cell_data = r.read_data(k)
        want = particle_frame(k)
        h.check(t == p_times[k] and sorted(point_data) == sorted(want),
                f"meshio particles.xmf frame {k}: t = {t}, arrays {sorted(point_data)}")
        for name, values in want.items():
            h.check(np.array_equal(point_data[name], values),
                    f"meshio particles.xmf frame {k}: {name} {point_data[name].shape} as in the "
                    "run file")

with meshio.xdmf.TimeSeriesReader(gas_xmf) as r:
    points, cells = r.read_points_cells()
    h.check(points.shape == (npoint, 3) and len(cells) == 1 and cells[0].type == "hexahedron"
            and len(cells[0].data) == ncell,
            f"meshio gas.xmf: {len(points)} points, {len(cells[0].data)} hexahedra")
    # The cell (i, j, k) of the fields is the hexahedron whose first corner is (i, j, k):
    # its centre lies half a cell above that corner.
    centre = points[cells[0].data].mean(axis=1)
    h.check(np.allclose(centre[1] - centre[0], [(points[1] - points[0])[0], 0, 0]),
            "meshio gas.xmf: cells in the fields' order, x fastest")
    h.check(r.num_steps == frames, f"meshio gas.xmf: {r.num_steps} steps")
    for k in (first, last):
        t, point_data, cell_data = r.read_data(k)
        want = gas_frame(k)
        h.check(t == g_times[k] and sorted(cell_data) == sorted(want),
                f"meshio gas.xmf frame {k}: t = {t}, cell arrays {sorted(cell_data)}")
        for name, values in want.items():
            h.check(np.array_equal(cell_data[name][0], values),
                    f"meshio gas.xmf frame {k}: {name} {cell_data[name][0].shape} as in the run "
                    "file")
        solid = cell_data["blocked"][0] == 1
        h.check(np.all(cell_data["velocity"][0][solid] == 0.0),
                f"meshio gas.xmf frame {k}: no gas velocity in the {int(solid.sum())} blocked cells")

print(f"test_readers: {time.monotonic() - t_start:.1f} s in all")
