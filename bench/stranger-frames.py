#!/usr/bin/python3
"""Memory a stranger can make the coupler take (issue 17): a coupler waiting for its nodes
on an ipc endpoint gets three connections that each send a 1 GiB frame; prints the
coupler's resident memory before and 6 s after. With run.max_message_size (256 MB by
default) each connection is closed at the frame's size header, before anything is stored.

Usage: bench/stranger-frames.py BIN_DIR CONFIG   (needs python3-zmq and ~3 GB free)
Measured (2-vCPU VM): this tree 15.7 -> 15.9 MB; the tree before the cap 15.7 MB -> 2.05 GB."""
import os
import subprocess
import sys
import time

import zmq

bin_dir, cfg = sys.argv[1], sys.argv[2]
ep = f"ipc:///tmp/wurster-stranger-frames-{os.getpid()}.sock"
run_dir = f"/tmp/wurster-stranger-frames-{os.getpid()}"
c = subprocess.Popen([os.path.join(bin_dir, "coupler"), "--config", cfg, "--bind", ep,
                      "--run-dir", run_dir], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                     text=True)
time.sleep(1.0)


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))


before = rss_kb(c.pid)
big = b"\0" * (1 << 30)
ctx = zmq.Context()
socks = []
for _ in range(3):
    d = ctx.socket(zmq.DEALER)
    d.setsockopt(zmq.LINGER, 0)
    d.connect(ep)
    d.send_multipart([b"M", big, b"x" * 60], copy=False)
    socks.append(d)
time.sleep(6)
after = rss_kb(c.pid)
alive = c.poll() is None
for d in socks:
    d.close()
ctx.term()
c.terminate()
c.communicate()
print(f"coupler resident memory: {before / 1e3:.1f} MB before, {after / 1e3:.1f} MB after three "
      f"1 GiB frames; coupler {'still running' if alive else 'died'}")
