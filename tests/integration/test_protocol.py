"""Processes started by hand, as on separate hosts (README "Running across hosts"): keys
from `wurster keys`, the coupler binds a TCP endpoint on one loopback address, the nodes
connect from another. (1) A short run completes and every process exits 0, while a node
without a key and one with another run's key are refused in the handshake (counted in the
coupler log) and give up, and a node with the key of another role is refused that role. (2) A tcp bind without keys is refused unless
run.insecure_tcp: true. (3) A node speaking another protocol version is refused with both
versions named; it cannot stop the run: the coupler waits for a proper node until
run.connect_timeout and only then fails."""
import os
import re
import socket
import subprocess
import time

import harness as h

COUPLER_HOST = "127.0.0.2"  # the "other host": a second loopback address
NODE_HOST = "127.0.0.1"


def free_port():
    with socket.socket() as s:
        s.bind((COUPLER_HOST, 0))
        return s.getsockname()[1]


def short_config(d, extra=""):
    with open(h.config("terminal-velocity.yaml")) as f:
        text = f.read().replace("end_time: 4.0", "end_time: 0.2" + extra)
    path = os.path.join(d, f"short{len(extra)}.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def start(args):
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def collect(procs, timeout=60):
    return {name: (p.communicate(timeout=timeout)[0], p.returncode) for name, p in procs.items()}


def show(res):
    for name, (log, rc) in res.items():
        print(f"--- {name} rc={rc}\n{log}")


d = h.tmpdir("manual")
cfg = short_config(d)
keys = os.path.join(d, "keys")
other_keys = os.path.join(d, "other-keys")
for k in (keys, other_keys):
    r = subprocess.run([h.exe("wurster"), "keys", k], capture_output=True, text=True)
    h.check(r.returncode == 0, f"wurster keys {k} exits 0 ({r.stderr.strip()})")
for name in ("coupler", "dem-node", "cfd-node", "drying-node"):
    mode = os.stat(os.path.join(keys, name + ".key")).st_mode & 0o777
    h.check(mode == 0o600, f"{name}.key has mode 0600 (0{mode:o})")


def key(name, folder=keys):
    return ["--key", os.path.join(folder, name + ".key")]


# (1) A run assembled by hand over TCP with keys; nodes connect from another address
# (ZeroMQ's "tcp://SOURCE:0;HOST:PORT").
port = free_port()
ep = f"tcp://{NODE_HOST}:0;{COUPLER_HOST}:{port}"
procs = {"coupler": start([h.exe("coupler"), "--config", cfg, "--bind",
                           f"tcp://{COUPLER_HOST}:{port}", "--run-dir", os.path.join(d, "run1")]
                          + key("coupler"))}
# A key is bound to its role: dem-node's keys in a file that says cfd-node get the cfd-node
# process past its own check, but the coupler refuses the role (started alone, so that the
# refusal is for the key, not for a role already taken).
with open(os.path.join(keys, "dem-node.key")) as f:
    doctored = f.read().replace("role: dem-node", "role: cfd-node")
doctored_path = os.path.join(d, "doctored.key")
with open(os.open(doctored_path, os.O_WRONLY | os.O_CREAT, 0o600), "w") as f:
    f.write(doctored)
r = subprocess.run([h.exe("cfd-node"), "--connect", ep, "--key", doctored_path,
                    "--connect-timeout", "10"], capture_output=True, text=True, timeout=30)
print(r.stderr)
h.check(r.returncode == 1 and "its key is the key of dem-node" in r.stderr,
        "a node with another role's key is refused that role")
# Strangers first: they must not get the roles.
procs["no-key"] = start([h.exe("dem-node"), "--connect", ep, "--connect-timeout", "3"])
procs["other-run"] = start([h.exe("cfd-node"), "--connect", ep, "--connect-timeout", "3"]
                           + key("cfd-node", other_keys))
# The run lasts ~0.1 s once its nodes are in: give the strangers' handshakes (refused by
# the coupler's ZAP handler within milliseconds of each connection attempt, retried by
# ZeroMQ) time to happen while the coupler still counts them (CI failed with 0 counted
# when all four started at once on an idle machine).
time.sleep(1.5)
procs["dem-node"] = start([h.exe("dem-node"), "--connect", ep] + key("dem-node"))
procs["cfd-node"] = start([h.exe("cfd-node"), "--connect", ep] + key("cfd-node"))
res = collect(procs)
show(res)
for name in ("coupler", "dem-node", "cfd-node"):
    h.check(res[name][1] == 0, f"hand-started {name} with its key exits 0")
for name in ("no-key", "other-run"):
    h.check(res[name][1] == 3, f"the node with {name} gives up (exit 3, no coupler answered)")
h.check("--key FILE" in res["no-key"][0], "the node without a key is told to use --key FILE")
h.check("refused this node's key" in res["other-run"][0],
        "the node with another run's key is told its key may be refused")
clog = res["coupler"][0]
h.check("dem-node connected" in clog and "with its key" in clog, "the nodes connect with keys")
m = re.search(r"(\d+) connection\(s\) failed the handshake", clog)
h.check(m and int(m.group(1)) >= 2, f"the coupler counts the refused handshakes ({m and m.group(1)})")
times, *_ = h.read_h5(os.path.join(d, "run1"))
h.check(abs(times[-1] - 0.2) < 1e-9, f"output reaches the end time ({times[-1]} s)")

# (2) No keys over tcp: refused, unless run.insecure_tcp says so.
port = free_port()
r = subprocess.run([h.exe("coupler"), "--config", cfg, "--bind", f"tcp://{COUPLER_HOST}:{port}",
                    "--run-dir", os.path.join(d, "run-nokey")], capture_output=True, text=True,
                   timeout=30)
h.check(r.returncode != 0 and "run.insecure_tcp" in r.stderr,
        f"a tcp bind without keys is refused naming run.insecure_tcp ({r.stderr.strip()})")
insecure = short_config(d, "\n  insecure_tcp: true")
procs = {"coupler": start([h.exe("coupler"), "--config", insecure, "--bind",
                           f"tcp://{COUPLER_HOST}:{port}", "--run-dir", os.path.join(d, "run2")])}
procs["dem-node"] = start([h.exe("dem-node"), "--connect", f"tcp://{COUPLER_HOST}:{port}"])
procs["cfd-node"] = start([h.exe("cfd-node"), "--connect", f"tcp://{COUPLER_HOST}:{port}"])
res = collect(procs)
show(res)
for name, (log, rc) in res.items():
    h.check(rc == 0, f"with run.insecure_tcp: true, {name} runs without keys and exits 0")

# (3) Version mismatch: refused, not fatal; the run fails only at run.connect_timeout.
short_wait = short_config(d, "\n  connect_timeout: 4")
port = free_port()
ep = f"tcp://{COUPLER_HOST}:{port}"
procs = {"coupler": start([h.exe("coupler"), "--config", short_wait, "--bind", ep,
                           "--run-dir", os.path.join(d, "run3")] + key("coupler"))}
procs["dem-node"] = start([h.exe("dem-node"), "--connect", ep, "--protocol-version", "9"]
                          + key("dem-node"))
procs["cfd-node"] = start([h.exe("cfd-node"), "--connect", ep] + key("cfd-node"))
res = collect(procs)
show(res)
for name, (log, rc) in res.items():
    h.check(rc != 0, f"{name} exits non-zero: no dem-node of this version came")
both = "speaks wurster.v1 protocol version 9, this build speaks version 2"
h.check(both in res["coupler"][0], "coupler names both versions")
h.check("dropped a message from a peer that has not completed the handshake" in
        res["coupler"][0], "the refused message is dropped, not fatal")
h.check("dem-node" in res["coupler"][0] and "run.connect_timeout" in res["coupler"][0],
        "the coupler fails for the missing dem-node at run.connect_timeout")
h.check(both in res["dem-node"][0] and "refused" in res["dem-node"][0],
        "the refused node is told why, with both versions")
