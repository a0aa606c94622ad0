"""Same-host shared-memory path for the large arrays (run.shared_memory, libs/transport
shared_segment.hpp): through the real processes, a run with it and a run without it give
bitwise the same particles, and the coupler's log shows which path the arrays and the
messages (the segment's mailbox or the socket) took.

Case (configs/dilute-cloud.yaml, 0.02 s): 512 pellets in a ramped upflow; its arrays (512
ids, 1536 positions, ...) are above the transport's raw-array threshold of 256 values, so
they travel outside the protobuf header: through the segment with run.shared_memory true
(after the first message each way, which offers the segment), as socket frames with false.
The two runs must agree exactly (the path moves bytes; any difference is a transport bug)."""
import os
import re

import h5py

import harness as h

cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "dilute-cloud.yaml")


def run(shared):
    out = h.tmpdir("shm")
    p = h.start_run(cfg, out, "run.end_time=0.02", f"run.shared_memory={shared}")
    log, _ = p.communicate(timeout=300)
    if p.returncode != 0:
        print(log)
    h.check(p.returncode == 0, f"run with run.shared_memory={shared} exited 0")
    with open(os.path.join(out, "logs", "coupler.log")) as f:
        text = f.read()
    m = re.search(r"large arrays sent: ([0-9.e+-]+) MB through shared memory, ([0-9.e+-]+) MB "
                  r"through the socket; messages sent: ([0-9]+) through shared memory \(mailbox\), "
                  r"([0-9]+) through the socket", text)
    h.check(m is not None, "the coupler's log reports the bytes and messages of each path")
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        o, c = f["frames/offset"][-1], f["frames/count"][-1]
        t = f["frames/time"][-1]
        x = f["particles/position"][o:o + c]
        v = f["particles/velocity"][o:o + c]
    h.check(abs(t - 0.02) < 1e-9, "the run reached 0.02 s")
    return float(m.group(1)), float(m.group(2)), x, v, int(m.group(3)), int(m.group(4))


shm_on, sock_on, x_on, v_on, mail_on, msock_on = run("true")
shm_off, sock_off, x_off, v_off, mail_off, msock_off = run("false")
print(f"messages: on {mail_on} mailbox, {msock_on} socket; off {mail_off} mailbox, "
      f"{msock_off} socket")
# Lockstep: after the handshake and the first exchange each way (which offer and map the
# segments), every step's requests go through the mailboxes; the handshake, the first
# step's messages and the final shutdown take the socket (20 steps, 2 requests each).
h.check(mail_on >= 30 and mail_on > 2 * msock_on, "with it, most messages went through the mailbox")
h.check(mail_off == 0 and msock_off > 40, "without it, every message went through the socket")
print(f"shared memory on: {shm_on:.3f} MB shared, {sock_on:.3f} MB socket; "
      f"off: {shm_off:.3f} MB shared, {sock_off:.3f} MB socket")
# 20 steps of 512 forces (12 kB) to dem-node and gas-side cell arrays to cfd-node: most of
# it shared once the first message each way has offered the segments.
h.check(shm_on > 0.0 and shm_on > 5.0 * sock_on, "with it, the arrays went through shared memory")
h.check(shm_off == 0.0 and sock_off > 0.0, "without it, everything went through the socket")
# The log prints 6 significant digits: each number is good to 5e-6 relative.
h.check(abs((shm_on + sock_on) - (shm_off + sock_off)) < 2e-5 * (shm_off + sock_off),
        "the same bytes were sent either way")
h.check((x_on == x_off).all() and (v_on == v_off).all(),
        "positions and velocities are bitwise the same with and without shared memory")
print("PASS")
