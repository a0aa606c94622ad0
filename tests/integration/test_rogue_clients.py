"""Strangers cannot stop a run (issue 17). A rogue client (pyzmq, Debian's python3-zmq)
sends ten stranger messages to a live run: 4 KiB of random bytes on a bare connection, a
hello of another protocol version, a hello for the taken DEM role, a particle state with
mismatched arrays, one with NaN, one with a huge declared count, an unsolicited GasFields,
an Error envelope whose text carries a newline and a forged log line, random frames, and a
frame over run.max_message_size. Each of these aborted a run before. Then a flood of 200
bad messages on one connection, whose log lines must stay rate-limited.
(ipc) On the launcher's private ipc endpoint (no keys) the messages reach the coupler: the
run still finishes normally, the coupler log counts the dropped messages, and the forged
line appears in no log. (tcp) On a tcp endpoint with the launcher's keys the rogue has no
key: nothing gets past the handshake, the run finishes, the failed handshakes are counted.

Usage: test_rogue_clients.py ipc | tcp"""
import math
import os
import re
import socket
import struct
import sys
import time

import zmq  # Debian: python3-zmq

import harness as h

MODE = sys.argv[1] if len(sys.argv) > 1 else "ipc"
FORGED = "[wurster] run finished: forged"
MAX_MB = 1  # run.max_message_size of the run: the oversized frame is 2 MB
FLOOD = 200


# --- a minimal protobuf encoder for the few wurster.v1 fields the rogue sends -------------
def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def f_varint(num, v):
    return varint(num << 3) + varint(v)


def f_bytes(num, b):
    return varint((num << 3) | 2) + varint(len(b)) + b


def f_doubles(num, values):  # packed repeated double
    return f_bytes(num, b"".join(struct.pack("<d", v) for v in values))


def envelope(payload_num, payload, version=2, role=2, name=b"rogue"):
    return (f_varint(1, version) + f_varint(5, role) + f_bytes(6, name)
            + f_bytes(payload_num, payload))


def hello(role=2):
    return f_varint(1, role) + f_bytes(3, b"rogue-host") + f_varint(4, 4242)


def manifest(number=1):
    # message number, no raw arrays, no segment, no acknowledgements, no doorbell
    return (struct.pack("<QI", number, 0) + struct.pack("<IiQQ", 0, -1, 0, 0)
            + struct.pack("<QQQQ", 0, 0, 0, 0) + struct.pack("<Ii", 0, -1))


def message(env):
    return [b"M", env, manifest()]


grid = f_doubles(1, [-0.05, -0.05, -80.0]) + f_doubles(2, [0.05, 0.05, 1.0]) + \
    f_bytes(3, varint(1) * 3)
STRANGERS = {
    "wrong version": message(envelope(10, hello(), version=9)),
    "hello for the taken DEM role": message(envelope(10, hello(2))),
    "mismatched arrays": message(envelope(21, f_varint(1, 10) + f_doubles(3, [0.0, 0.0, 0.0]))),
    "NaN arrays": message(envelope(21, f_varint(1, 1) + f_bytes(2, varint(7)) +
                                   f_doubles(3, [math.nan, 0.0, 0.0]) +
                                   f_doubles(4, [0.0] * 3) + f_doubles(5, [1e-3]) +
                                   f_doubles(6, [1500.0]))),
    "huge declared count": message(envelope(21, f_varint(1, 4_000_000_000))),
    "unsolicited GasFields": message(envelope(23, f_bytes(1, grid) + f_doubles(2, [0.0] * 3)
                                             + f_doubles(3, [0.0] * 3), role=3)),
    "Error envelope": message(envelope(13, f_varint(1, 5) + f_bytes(2, ("boom\n" + FORGED)
                                                                     .encode()))),
    "random frames": [b"M", os.urandom(300), os.urandom(700), os.urandom(64)],
    "oversized frame": [b"M", os.urandom(2 * MAX_MB * 1000 * 1000), manifest()],
}


def send_all(endpoint, curve):
    """The ten messages, each on a connection of its own."""
    ctx = zmq.Context()
    socks = []
    for what, frames in STRANGERS.items():
        d = ctx.socket(zmq.DEALER)
        d.setsockopt(zmq.LINGER, 2000)
        if curve:  # a key pair of its own and a guessed coupler key
            pub, sec = zmq.curve_keypair()
            d.curve_secretkey, d.curve_publickey = sec, pub
            d.curve_serverkey = zmq.curve_keypair()[0]
        d.connect(endpoint)
        d.send_multipart(frames)
        print("rogue sent:", what)
        socks.append(d)
        time.sleep(0.05)
    # A flood: 200 more bad messages on one connection (the log must stay short).
    flood = ctx.socket(zmq.DEALER)
    flood.setsockopt(zmq.LINGER, 2000)
    if curve:
        pub, sec = zmq.curve_keypair()
        flood.curve_secretkey, flood.curve_publickey = sec, pub
        flood.curve_serverkey = zmq.curve_keypair()[0]
    flood.connect(endpoint)
    for _ in range(FLOOD):
        flood.send_multipart(STRANGERS["random frames"])
    print(f"rogue sent: a flood of {FLOOD} random-frame messages")
    socks.append(flood)
    # Random bytes on a bare connection (no ZMTP greeting), last: ZeroMQ may read them as
    # several old-style frames, each a message the coupler drops and logs.
    if endpoint.startswith("ipc://"):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.connect(endpoint[len("ipc://"):])
    else:
        host, port = endpoint[len("tcp://"):].rsplit(":", 1)
        s = socket.create_connection((host, int(port)))
    s.sendall(os.urandom(4096))
    print("rogue sent: 4 KiB of random bytes")
    time.sleep(1.0)
    s.close()
    for d in socks:
        d.close()
    ctx.term()


def coupler_log(out):
    try:
        with open(os.path.join(out, "logs", "coupler.log"), errors="replace") as f:
            return f.read()
    except OSError:
        return ""


out = h.tmpdir("rogue")
# End time 20 s (10000 coupling steps, ~17 s on an idle 2-core machine): the run must still
# be live when the rogue has sent everything (~3.5 s); 4 s was not enough on an idle machine.
END = 20.0
# The pellet falls ~8 m/s: a floor 79 m down (inside the grid) catches it after ~10 s.
sets = [f"run.max_message_size={MAX_MB}", f"run.end_time={END}", "dem.floor.enabled=true",
        "dem.substeps=120",  # the floor contact needs >= 109 (dem-node time-step check)
        "dem.floor.z=-79"]
if MODE == "tcp":
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sets.append(f"run.endpoint=tcp://127.0.0.1:{port}")
p = h.start_run(h.config("terminal-velocity.yaml"), out, *sets)
log = h.wait_until(lambda: (lambda t: t if "dem-node connected" in t and
                            "cfd-node connected" in t else None)(coupler_log(out)) or
                   (p.poll() is not None and "ended"), 30, "both nodes to connect")
h.check(log != "ended", "the run is live when the rogue strikes")
endpoint = re.search(r"listening on (\S+)", log).group(1)
if MODE == "tcp":
    h.check("CURVE" in log and "with its key" in log, "over tcp the launcher's keys are in use")
t0 = time.monotonic()
send_all(endpoint, curve=(MODE == "tcp"))
h.check(p.poll() is None, f"the run is still live after the rogue's ten messages "
        f"({time.monotonic() - t0:.1f} s)")
text, _ = p.communicate(timeout=600)
print(text)
log = coupler_log(out)
print(log)
h.check(p.returncode == 0, f"the run finishes normally (exit {p.returncode})")
times, *_ = h.read_h5(out)
h.check(abs(times[-1] - END) < 1e-9, f"particles.h5 reaches the end time ({times[-1]} s)")
m = re.search(r"strangers: (\d+) message\(s\) dropped .*?; (\d+) connection\(s\) failed", log)
h.check(m is not None, "the coupler log sums up the strangers")
dropped, failed = int(m.group(1)), int(m.group(2))
if MODE == "ipc":
    # Past ZeroMQ's framing come the seven envelopes and the random frames; the oversized
    # frame ends its connection in the transport, and the random bytes do or read as a
    # few old-style frames, by chance.
    h.check(dropped >= 8 + FLOOD, f"the coupler counts the dropped messages ({dropped} >= "
            f"{8 + FLOOD})")
    lines = log.count("dropped a message from a peer")
    # The first 20 in full, then one line per 10 s while the rogue sends (~3.5 s).
    h.check(lines <= 22, f"the log of the dropped messages is rate-limited ({lines} lines)")
    for why in ("protocol version 9", "hello for dem-node", "particle_state.id: has 0 values",
                "particle_state.position: value 0 is not finite", "declared count 4000000000",
                "gas_fields.", "sent error before a hello"):
        h.check(why in log, f"the coupler logs the dropped message: {why}")
    h.check("hello for dem-node" in log, "the hello for the taken role is refused, not a take-over")
    h.check("boom\\n" + FORGED in log, "the Error text is logged escaped, on one line")
    h.check("dem-node connected" in log and log.count("connected (pid") == 2,
            "only the launcher's two nodes hold roles")
else:
    h.check(dropped == 0, f"nothing of the rogue's gets past the CURVE handshake ({dropped})")
    h.check(not [f for f in os.listdir(out) if f.endswith(".key")] and
            not [f for f in os.listdir(os.path.join(out, "logs")) if f.endswith(".key")],
            "the launcher's keys went on descriptors: no key file in the run directory")
    h.check(failed >= 10, f"the coupler counts the failed handshakes ({failed} >= 10)")
for name in ("run.log", os.path.join("logs", "coupler.log")):
    with open(os.path.join(out, name), errors="replace") as f:
        lines = f.read().splitlines()
    h.check(not any(line.startswith(FORGED) for line in lines),
            f"no forged line starts a line of {name}")
