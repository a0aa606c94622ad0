"""Sockets left in /tmp by killed runs (a SIGKILLed launcher cannot remove its ipc socket):
the next run's launcher removes those named wurster-PID-N.sock whose PID is no running
process and that are older than a minute, and leaves alone a socket of a live process, a
fresh one, and a plain file of the same name."""
import os
import socket
import subprocess
import time

import harness as h

cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "configs", "dilute-cloud.yaml")


def dead_pid():
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid  # reaped: no such process now (reuse within this test is negligible)


def make_socket(path, age_s):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.bind(path)
    s.close()  # the file stays, as after a SIGKILL
    t = time.time() - age_s
    os.utime(path, (t, t))


tag = 90000 + os.getpid() % 9000
stale = f"/tmp/wurster-{dead_pid()}-{tag}.sock"
live = f"/tmp/wurster-{os.getpid()}-{tag}.sock"
fresh = f"/tmp/wurster-{dead_pid()}-{tag + 1}.sock"
plain = f"/tmp/wurster-{dead_pid()}-{tag + 2}.sock"
try:
    make_socket(stale, 600)
    make_socket(live, 600)
    make_socket(fresh, 0)
    with open(plain, "w") as f:
        f.write("not a socket")
    os.utime(plain, (time.time() - 600, time.time() - 600))

    out = h.tmpdir("stale")
    p = h.start_run(cfg, out, "run.end_time=0.002")
    log, _ = p.communicate(timeout=120)
    h.check(p.returncode == 0, "the run exited 0")
    h.check(not os.path.exists(stale), "the old socket of a dead process was removed")
    h.check(os.path.exists(live), "the socket of a live process was left")
    h.check(os.path.exists(fresh), "a socket younger than a minute was left")
    h.check(os.path.exists(plain), "a plain file of that name was left")
    h.check("socket(s) in /tmp left by killed runs" in log, "the launcher said what it removed")
    # The run's own socket is gone after it ended normally.
    h.check(not any(n.startswith(f"wurster-{p.pid}-") for n in os.listdir("/tmp")),
            "the run removed its own socket")
finally:
    for f in (stale, live, fresh, plain):
        if os.path.exists(f):
            os.remove(f)
print("PASS")
