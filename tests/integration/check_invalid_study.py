"""One invalid study file (tests/invalid-studies/): `wurster study FILE --check` and
`wurster study FILE --output DIR` must both refuse it with exit code 2, print every
`# expect:` line of the file in the error, and create no output folder."""
import os
import subprocess
import sys

import harness as h

path = sys.argv[1]
with open(path) as f:
    expects = [l.split("# expect:", 1)[1].strip() for l in f if l.startswith("# expect:")]
if not expects:
    h.fail(f"{path} has no '# expect:' line")
for mode in ("--check", "run"):
    out = os.path.join(h.tmpdir("invalid-study"), "out")
    args = [h.exe("wurster"), "study", path, "--output", out] + (["--check"] if mode == "--check" else [])
    p = subprocess.run(args, capture_output=True, text=True, timeout=60)
    print(f"{mode}: rc={p.returncode} stderr: {p.stderr.strip()}")
    h.check(p.returncode == 2, f"wurster study {mode} exits 2")
    for e in expects:
        h.check(e in p.stderr, f"wurster study {mode} says '{e}'")
    h.check(not os.path.exists(out), "no output folder was created")
