"""One invalid config: `wurster check` and `wurster run` must both refuse it with exit code 2,
print every `# expect:` line of the file in the error, and create no run directory."""
import os
import subprocess
import sys

import harness as h

path = sys.argv[1]
with open(path, errors="surrogateescape") as f:  # a file may hold invalid UTF-8 on purpose
    expects = [l.split("# expect:", 1)[1].strip() for l in f if l.startswith("# expect:")]
if not expects:
    h.fail(f"{path} has no '# expect:' line")
for cmd in ("check", "run"):
    out = os.path.join(h.tmpdir("invalid"), "run")
    args = [h.exe("wurster"), cmd, path] + (["--output", out] if cmd == "run" else [])
    p = subprocess.run(args, capture_output=True, text=True, errors="replace",
                       timeout=60)
    print(f"{cmd}: rc={p.returncode} stderr: {p.stderr.strip()}")
    h.check(p.returncode == 2, f"wurster {cmd} exits 2")
    for e in expects:
        h.check(e in p.stderr, f"wurster {cmd} says '{e}'")
    if cmd == "run":
        h.check(not os.path.exists(out), "no run directory was created")
