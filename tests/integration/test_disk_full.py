"""A full disk (issue 17): the run stops with "no space left on DEVICE while writing FRAME at
step N" instead of "failed at step 0" and an HDF5 error stack, and every frame written
before stays readable by a plain reader (h5py without SWMR, the .xmf's XML).

The disk is a real one: a 8 MiB tmpfs mounted for the test, so the writes fail with
ENOSPC as on a full drive. Mounting needs root (CAP_SYS_ADMIN); without it the test says
so and is reported as skipped (exit 77), never as passed."""
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import h5py  # Debian's python3-h5py

import harness as h

mnt = h.tmpdir("diskfull")
m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=8m", "tmpfs", mnt],
                   capture_output=True, text=True)
if m.returncode != 0:
    print(f"SKIP: cannot mount a tmpfs here ({m.stderr.strip()}); needs root")
    sys.exit(77)
try:
    out = os.path.join(mnt, "run")
    # 1000 particles, a frame every coupling step: the 8 MiB fill in about 65 frames.
    sets = ["run.end_time=100", "run.coupling_dt=1e-3", "run.output_interval=0",
            "dem.insertion.lattice.count=[10, 10, 10]",
            "dem.insertion.lattice.origin=[-0.02, -0.02, 0.02]",
            "dem.insertion.lattice.spacing=[0.004, 0.004, 0.004]", "grid.cells=[4, 4, 20]",
            "dem.floor.enabled=true", "grid.lower=[-0.05, -0.05, 0]", "grid.upper=[0.05, 0.05, 1.0]"]
    p = h.start_run(h.config("terminal-velocity.yaml"), out, *sets)
    log, _ = p.communicate(timeout=120)
    print(log[-3000:])
    h.check(p.returncode == 1, f"the run stops with exit code 1 (got {p.returncode})")
    msg = re.search(r"no space left on tmpfs \(tmpfs, mounted on " + re.escape(mnt) +
                    r"\) while writing frame (\d+) \(t = [0-9.e-]+ s\) to "
                    r"(particles\.h5|gas\.h5|particles\.xmf|gas\.xmf|exchange\.csv) at step (\d+)",
                    log)
    h.check(msg is not None, "the message names the disk, the file, the frame and the step")
    frame, step = int(msg.group(1)), int(msg.group(3))
    h.check(step > 10 and frame > 10, f"it is the step where the disk filled ({step}), not 0")
    error = [l for l in log.splitlines() if l.startswith("[wurster] error:")]
    h.check(len(error) == 1 and msg.group(0) in error[0] and "errno" not in error[0] and
            "HDF5" not in error[0], "the error line carries no raw HDF5 error stack")
    for name in ("particles", "gas"):
        with h5py.File(os.path.join(out, name + ".h5"), "r") as f:  # plain, no SWMR
            times = f["frames/time"][:]
            h.check(len(times) >= frame, f"{name}.h5 opens plainly with {len(times)} frames "
                                         f"(>= {frame})")
            h.check(all(b > a for a, b in zip(times, times[1:])), f"{name}.h5 times increase")
            if name == "particles":
                counts, offsets = f["frames/count"][:], f["frames/offset"][:]
                pos = f["particles/position"][:]
                h.check(all(c == 1000 for c in counts) and offsets[-1] + counts[-1] <= len(pos),
                        "every frame's 1000 particles are there")
        tree = ET.parse(os.path.join(out, name + ".xmf"))  # well-formed, complete frames only
        grids = [g for g in tree.iter("Grid") if g.get("GridType") != "Collection"]
        h.check(frame <= len(grids) <= len(times), f"{name}.xmf lists {len(grids)} frames")
finally:
    subprocess.run(["umount", "-l", mnt])
