"""One refused `wurster slurm` (tests/invalid-slurm/): the config of the file with the
options of its `# slurm:` line must be refused with exit code 2, every `# expect:` line of
the file in the error, and no script written."""
import os
import shlex
import subprocess
import sys

import harness as h

path = sys.argv[1]
with open(path) as f:
    lines = f.read().splitlines()
expects = [l.split("# expect:", 1)[1].strip() for l in lines if l.startswith("# expect:")]
options = [l.split("# slurm:", 1)[1] for l in lines if l.startswith("# slurm:")]
if not expects or len(options) != 1:
    h.fail(f"{path} needs '# expect:' lines and one '# slurm:' line")
script = os.path.join(h.tmpdir("invalid-slurm"), "job.sh")
args = [h.exe("wurster"), "slurm", path, "--script", script] + shlex.split(options[0])
p = subprocess.run(args, capture_output=True, text=True, timeout=60)
print(f"rc={p.returncode} stderr: {p.stderr.strip()}")
h.check(p.returncode == 2, "wurster slurm exits 2")
for e in expects:
    h.check(e in p.stderr, f"wurster slurm says '{e}'")
h.check(not os.path.exists(script), "no script was written")
