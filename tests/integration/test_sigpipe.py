"""SIGPIPE is ignored in every process (issue 17): when the coupler died, cfd-node died of
signal 13 with an empty log. Each executable is started as a user would start it by hand
(default SIGPIPE disposition, not the launcher's inherited SIG_IGN) and
 - while it waits for a coupler that is not there, its /proc status shows SIGPIPE ignored;
 - writing its usage to a pipe whose reader is gone, it is not killed by SIGPIPE."""
import os
import signal
import subprocess
import time

import harness as h

SIGPIPE_BIT = 1 << (signal.SIGPIPE - 1)


def ignored(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("SigIgn:"):
                return int(line.split()[1], 16) & SIGPIPE_BIT != 0
    return False


absent = "ipc://" + os.path.join(h.tmpdir("sigpipe"), "nobody.sock")
waiting = {name: [h.exe(name), "--connect", absent, "--connect-timeout", "20"]
           for name in ("dem-node", "cfd-node", "drying-node")}
cfg = os.path.join(h.tmpdir("sigpipe-cfg"), "c.yaml")
with open(cfg, "w") as f:
    f.write("run: {name: sigpipe}\n")
waiting["coupler"] = [h.exe("coupler"), "--config", cfg, "--bind", absent + "x",
                      "--run-dir", h.tmpdir("sigpipe-run")]
for name, args in waiting.items():
    # restore_signals (the default) gives the child SIGPIPE's default disposition back.
    p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         restore_signals=True)
    try:
        time.sleep(0.5)
        h.check(p.poll() is None and ignored(p.pid), f"{name}: SIGPIPE ignored while it runs")
    finally:
        p.kill()
        p.wait()

for name in ("wurster", "coupler", "dem-node", "cfd-node", "drying-node"):
    r, w = os.pipe()
    os.close(r)  # nobody will read: the first write gets EPIPE (or SIGPIPE)
    p = subprocess.run([h.exe(name), "--help"], stdout=w, stderr=w, timeout=30,
                       restore_signals=True)
    os.close(w)
    h.check(p.returncode != -signal.SIGPIPE,
            f"{name} --help into a closed pipe: not killed by SIGPIPE (rc {p.returncode})")
