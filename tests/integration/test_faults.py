"""Fault handling through the launcher: each process killed with SIGKILL mid-run, a node
hung with SIGSTOP, and Ctrl-C. After a fault the others must stop within 5 s, the launcher
exits non-zero with a message naming the process and its last step, and no process is
left. After Ctrl-C the run stops cleanly and the HDF5 output is readable.

Usage: test_faults.py kill dem-node | kill cfd-node | kill drying-node | kill coupler |
       hang dem-node | hang cfd-node | interrupt"""
import os
import signal
import sys
import time

import harness as h

# A long run of 1000 particles with drying on, so every process is busy when we strike.
LONG = ["run.end_time=1000", "run.coupling_dt=1e-3", "run.output_interval=0.01",
        "dem.insertion.lattice.count=[10, 10, 10]", "dem.insertion.lattice.origin=[-0.02, -0.02, 0.02]",
        "dem.insertion.lattice.spacing=[0.004, 0.004, 0.004]", "grid.cells=[4, 4, 20]",
        "dem.floor.enabled=true", "drying.enabled=true", "run.heartbeat_timeout=2.0"]


def start():
    out = h.tmpdir("fault")
    p = h.start_run(h.config("terminal-velocity.yaml"), out, *LONG,
                    "grid.lower=[-0.05, -0.05, 0]", "grid.upper=[0.05, 0.05, 1.0]")
    pids = h.wait_until(lambda: (lambda d: d if len(d) >= 4 else None)(h.started_pids(out)), 20,
                        "the launcher to start four processes")
    h.wait_until(lambda: h.progress_step(out) >= 20 or p.poll() is not None, 60,
                 "the run to make progress")
    if p.poll() is not None:
        print(p.stdout.read())
        h.fail("run ended before the fault was injected")
    return p, out, pids


def finish(p, pids, t_fault, limit):
    try:
        log, _ = p.communicate(timeout=30)
    except Exception:
        p.kill()
        h.fail("launcher did not exit within 30 s")
    t_end = time.monotonic()
    print(log)
    h.check(t_end - t_fault < limit, f"launcher exited {t_end - t_fault:.2f} s after the fault (< {limit} s)")
    for name, pid in pids.items():
        h.check(not h.alive(pid), f"{name} (pid {pid}) is gone")
    return log


def kill(name):
    p, out, pids = start()
    t0 = time.monotonic()
    os.kill(pids[name], signal.SIGKILL)
    log = finish(p, pids, t0, 5.0)
    h.check(p.returncode != 0, f"exit code {p.returncode} is non-zero")
    h.check(f"{name} (pid {pids[name]}) was killed by signal 9 (KILL)" in log,
            f"message names {name} and SIGKILL")
    h.check("last completed coupling step" in log, "message gives the last step")
    # Output written before the crash stays readable.
    times, counts, *_ = h.read_h5(out)
    h.check(len(times) >= 1 and h.xmf_frames(out) == len(times),
            f"particles.h5 readable after the crash ({len(times)} frames, XDMF agrees)")
    # The readers' index the .xmf points into: written by the coupler's close() or, when the
    # coupler itself was killed, by the launcher's recovery.
    import h5py  # Debian's python3-h5py
    last = len(times) - 1
    with h5py.File(os.path.join(out, "particles.xdmf.h5"), "r") as f:
        h.check(f[f"frame_{last}/position"].shape == (counts[last], 3),
                f"particles.xdmf.h5 has frame {last} with its {counts[last]} particles")


def hang(name):
    p, out, pids = start()
    t0 = time.monotonic()
    os.kill(pids[name], signal.SIGSTOP)
    # heartbeat_timeout (2 s) + the launcher's grace period (2 s) < 5 s.
    log = finish(p, pids, t0, 5.0)
    h.check(p.returncode != 0, f"exit code {p.returncode} is non-zero")
    h.check(f"{name} stopped responding" in log, f"message names the hung {name}")
    h.check("last completed step was" in log, "message gives its last step")


def interrupt():
    p, out, pids = start()
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    log = finish(p, pids, t0, 5.0)
    h.check(p.returncode == 130, f"exit code {p.returncode} is 130 (interrupted)")
    h.check("run interrupted at last completed coupling step" in log, "launcher reports the stop")
    times, counts, offsets, vel, pos = h.read_h5(out)
    h.check(len(times) >= 2, f"HDF5 readable with {len(times)} frames")
    h.check(h.xmf_frames(out) == len(times), "XDMF lists exactly the HDF5 frames")
    h.check(int(offsets[-1] + counts[-1]) == len(vel), "the last frame is complete")
    for name in ("coupler", "dem-node", "cfd-node", "drying-node"):
        with open(os.path.join(out, "logs", name + ".log")) as f:
            text = f.read()
        if name != "coupler":
            h.check("shutdown after step" in text, f"{name} shut down cleanly")


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "kill":
        kill(sys.argv[2])
    elif what == "hang":
        hang(sys.argv[2])
    elif what == "interrupt":
        interrupt()
    else:
        h.fail("unknown mode " + what)
