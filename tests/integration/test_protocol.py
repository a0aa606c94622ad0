"""Processes started by hand, as on separate hosts: the coupler binds a TCP endpoint, the
nodes connect with --connect. (1) A short run completes and every process exits 0.
(2) A node speaking another protocol version is refused; both versions are named and every
process exits non-zero."""
import os
import socket
import subprocess

import harness as h


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def short_config(d):
    with open(h.config("terminal-velocity.yaml")) as f:
        text = f.read().replace("end_time: 4.0", "end_time: 0.2")
    path = os.path.join(d, "short.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def start(args):
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def collect(procs, timeout=60):
    return {name: (p.communicate(timeout=timeout)[0], p.returncode) for name, p in procs.items()}


d = h.tmpdir("manual")
cfg = short_config(d)

# (1) A run assembled by hand over TCP.
port = free_port()
ep = f"tcp://127.0.0.1:{port}"
procs = {"coupler": start([h.exe("coupler"), "--config", cfg, "--bind", f"tcp://*:{port}",
                           "--run-dir", os.path.join(d, "run1")])}
procs["dem-node"] = start([h.exe("dem-node"), "--connect", ep])
procs["cfd-node"] = start([h.exe("cfd-node"), "--connect", ep])
res = collect(procs)
for name, (log, rc) in res.items():
    print(f"--- {name} rc={rc}\n{log}")
    h.check(rc == 0, f"hand-started {name} exits 0")
times, *_ = h.read_h5(os.path.join(d, "run1"))
h.check(abs(times[-1] - 0.2) < 1e-9, f"output reaches the end time ({times[-1]} s)")

# (2) Version mismatch.
port = free_port()
ep = f"tcp://127.0.0.1:{port}"
procs = {"coupler": start([h.exe("coupler"), "--config", cfg, "--bind", f"tcp://127.0.0.1:{port}",
                           "--run-dir", os.path.join(d, "run2")])}
procs["dem-node"] = start([h.exe("dem-node"), "--connect", ep, "--protocol-version", "9"])
procs["cfd-node"] = start([h.exe("cfd-node"), "--connect", ep])
res = collect(procs)
for name, (log, rc) in res.items():
    print(f"--- {name} rc={rc}\n{log}")
    h.check(rc != 0, f"{name} exits non-zero after the refusal")
both = "speaks wurster.v1 protocol version 9, this build speaks version 2"
h.check(both in res["coupler"][0], "coupler names both versions")
h.check(both in res["dem-node"][0] and "refused" in res["dem-node"][0],
        "the refused node is told why, with both versions")
