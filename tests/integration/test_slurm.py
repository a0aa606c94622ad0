"""`wurster slurm` (docs/running.md, "On a Slurm cluster"; issue 20): the batch script's
content, and the script run end to end on this machine with a stand-in for srun.

Content (no Slurm needed): the #SBATCH lines of the options given, the tasks of each process
(the coupler 1, dem-node dem.ranks, cfd-node 1, drying-node 1 when enabled), each process's
command line as `wurster run` builds it (the resolved config, the tcp endpoint, the run's
key of each role), the config and run directory as absolute paths, `wurster prepare` with
the overrides and the DEM's and the gas solver's threads = --cpus-per-task, --restart passed to prepare and the
coupler; `bash -n` and shellcheck (when installed) on every script. Refusals are data:
tests/invalid-slurm/ (check_invalid_slurm.py).

End to end: tests/integration/fake-slurm/srun drops srun's options and starts the step's
program here (under mpirun for a step of several tasks), so the script's own lines run: the
preparation, the keys (the coupler must accept each node's), the restart. Job 1 runs the
600-pellet case of integration.coupled_ranks on 2 DEM ranks (one without mpirun) to step 21
with a checkpoint at step 20; job 2, a script written with --restart and dem.ranks 1,
continues it to step 40; every output must be bitwise that of one uninterrupted `wurster
run` (dem.neighbor.sort_interval 0; tolerance 0, as integration.coupled_restart_ranks:
the DEM state divides anew on any rank count and one process sums in the ranks' id order).
What the stand-in cannot check is Slurm's own part (placement, --exact, --mpi, --nodelist).
"""
import os
import re
import shutil
import subprocess
import sys

import numpy as np

import harness as h
import h5py

cfg = h.test_config("coupled-ranks.yaml")
fake = os.path.join(h.SOURCE, "tests", "integration", "fake-slurm")
work = h.tmpdir("slurm")


def slurm(*args):
    p = subprocess.run([h.exe("wurster"), "slurm", *args], capture_output=True, text=True,
                       timeout=120)
    print(f"wurster slurm {' '.join(args)}: rc={p.returncode}", p.stderr[-600:])
    h.check(p.returncode == 0, "wurster slurm exits 0")
    return p.stdout


def syntax(text, what):
    path = os.path.join(work, "check.sh")
    with open(path, "w") as f:
        f.write(text)
    p = subprocess.run(["bash", "-n", path], capture_output=True, text=True)
    h.check(p.returncode == 0, f"{what}: bash -n accepts the script {p.stderr}")
    if shutil.which("shellcheck"):
        p = subprocess.run(["shellcheck", path], capture_output=True, text=True)
        h.check(p.returncode == 0, f"{what}: shellcheck finds nothing {p.stdout[-1500:]}")


def steps(text):
    """{program: (srun options, program arguments)} of the script's srun lines."""
    found = {}
    for m in re.finditer(r"^srun (.*) \\\n    \"\$\{BIN\}/([a-z-]+)\" (.*) > ", text, re.M):
        found[m.group(2)] = (m.group(1).split(), m.group(3))
    return found


# 1. Content.
run_dir = os.path.join(work, "run")
text = slurm(cfg, "--output", run_dir, "--nodes", "2", "--ntasks-per-node", "3",
             "--cpus-per-task", "2", "--time", "1-02:00:00", "--partition", "short",
             "--account", "proj1", "--sbatch=--mem=8G", "--set", "dem.ranks=4")
syntax(text, "4 ranks")
sbatch = re.findall(r"^#SBATCH (.*)$", text, re.M)
h.check(sbatch == ["--job-name=wurster-coupled-ranks", "--nodes=2", "--ntasks=6",
                   "--cpus-per-task=2", "--ntasks-per-node=3", "--time=1-02:00:00",
                   "--partition=short", "--account=proj1", "--mem=8G"],
        f"the #SBATCH lines: {sbatch}")
h.check(text.startswith("#!/bin/bash\n"), "a bash script")
h.check(f"\nCONFIG={os.path.abspath(cfg)}\n" in text, "the config by its absolute path")
h.check(f"\nRUN_DIR={os.path.abspath(run_dir)}\n" in text, "the run directory, absolute")
h.check(f"\nBIN={os.path.realpath(h.BIN)}\n" in text, "the executables of this build")
prepare = re.search(r"^(.*) > /dev/null \|\| exit \$\?$", text, re.M)
h.check(prepare is not None, "the run directory is prepared by wurster prepare")
prepare = prepare.group(1)
h.check(prepare.startswith('"${BIN}/wurster" prepare "${CONFIG}" --output "${RUN_DIR}" '
                           '--run-id "${RUN_ID}"') and "--restart" not in prepare and
        "--set dem.ranks=4 --set dem.threads=2 --set cfd.fv.threads=2 "
        "--set \"run.endpoint=tcp://*:${PORT}\"" in prepare,
        f"prepare: the config, the overrides, the threads = --cpus-per-task: {prepare}")
s = steps(text)
h.check(sorted(s) == ["cfd-node", "coupler", "dem-node"], f"one srun step a process: {sorted(s)}")
for name, tasks in (("coupler", 1), ("dem-node", 4), ("cfd-node", 1)):
    h.check(f"--ntasks={tasks}" in s[name][0] and "--cpus-per-task=2" in s[name][0],
            f"{name}: {tasks} task(s) of 2 CPUs ({' '.join(s[name][0])})")
h.check('"--nodelist=${COUPLER_HOST}"' in s["coupler"][0], "the coupler on the batch host")
h.check("--mpi=pmix" in s["dem-node"][0] and "--mpi=pmix" not in s["cfd-node"][0],
        "the ranked step with srun --mpi=pmix, the others without")
h.check(s["coupler"][1] == '--config "${RUN_DIR}/config.resolved.yaml" --bind "tcp://*:${PORT}" '
        '--run-dir "${RUN_DIR}" --run-id "${RUN_ID}" --key "${KEYS}/coupler.key"',
        f"the coupler's command line: {s['coupler'][1]}")
for name in ("dem-node", "cfd-node"):
    h.check(re.fullmatch(r'--connect "tcp://\$\{COUPLER_HOST\}:\$\{PORT\}" --heartbeat-interval '
                         r'0\.2\d* --heartbeat-timeout 2\.0* --connect-timeout 30\.0* '
                         f'--key "\\${{KEYS}}/{name}.key"', s[name][1]) is not None,
            f"{name}'s command line: {s[name][1]}")
h.check("PORT=$((20000 + SLURM_JOB_ID % 40000))" in text, "the port from the job's id")

text = slurm(cfg, "--output", run_dir, "--restart", "--set", "drying.enabled=true",
             "--port", "6123", "--mpi", "default")
syntax(text, "restart with drying")
s = steps(text)
h.check(sorted(s) == ["cfd-node", "coupler", "dem-node", "drying-node"],
        f"drying-node has its step: {sorted(s)}")
h.check('--key "${KEYS}/drying-node.key"' in s["drying-node"][1], "drying-node's own key")
h.check('--restart-from "${RESTART_FROM}"' in s["coupler"][1] and
        re.search(r"^RESTART_FROM=.* prepare .* --restart ", text, re.M) is not None,
        "--restart: prepare finds the checkpoint, the coupler continues from it")
h.check("\nPORT=6123\n" in text and not any("--mpi" in o for o, _ in s.values()),
        "--port and --mpi default (no --mpi) are taken")
h.check(re.findall(r"^#SBATCH --ntasks=(\d+)$", text, re.M) == ["4"], "4 tasks with drying")

# The user's text reaches the shell as text: a path with $(...), ${...} and a quote, and an
# override with them, expand to nothing else.
odd = os.path.join(work, "x $(touch pwned) ${HOME} it's")
text = slurm(cfg, "--output", odd, "--set", "run.name=a$(touch pwned)b")
syntax_ok = subprocess.run(["bash", "-n"], input=text, capture_output=True, text=True)
h.check(syntax_ok.returncode == 0, "the script with odd names parses")
assign = "\n".join(l for l in text.splitlines() if re.match(r"(BIN|CONFIG|RUN_DIR)=", l))
p = subprocess.run(["bash", "-c", assign + '\nprintf %s "$RUN_DIR"'], capture_output=True,
                   text=True, cwd=work)
h.check(p.stdout == odd and not os.path.exists(os.path.join(work, "pwned")),
        f"RUN_DIR is the path as given, nothing ran: {p.stdout!r}")
h.check(" --set 'run.name=a$(touch pwned)b' " in text and
        "#SBATCH --job-name=wurster\n" in text,
        "an override in single quotes; a run name #SBATCH cannot take is left out of the job name")

# 2. End to end through the stand-in srun.
ranks = 2 if shutil.which("mpirun") else 1
env = dict(os.environ, PATH=fake + os.pathsep + os.environ["PATH"], SLURMD_NODENAME="localhost")
same = ["--set", "dem.neighbor.sort_interval=0", "--set", "run.checkpoint_interval=0.01"]
job_dir = os.path.join(work, "the job's run")  # quoted in the script, as any path


def job(n, *args):
    script = os.path.join(work, f"job{n}.sh")
    slurm(cfg, "--output", job_dir, "--script", script, *same, *args)
    p = subprocess.run(["bash", script], env=dict(env, SLURM_JOB_ID=str(1000 + n)),
                       capture_output=True, text=True, timeout=600)
    print(f"--- job {n}: rc={p.returncode}", p.stdout[-800:], p.stderr[-1500:])
    h.check(p.returncode == 0, f"job {n} exits 0")
    h.check(not os.path.exists(os.path.join(job_dir, "keys")), f"job {n} removed its keys")
    return p


job(1, "--set", f"dem.ranks={ranks}", "--set", "run.end_time=0.0105")
with open(os.path.join(job_dir, "logs", "coupler.log")) as f:
    log = f.read()
h.check("CURVE: only the run's keys" in log and
        "0 connection(s) failed the handshake" in log, "job 1: tcp with the job's keys")
h.check(ranks == 1 or all(f"rank {r} of {ranks}" in log for r in range(ranks)),
        f"job 1: the coupler connected the {ranks} DEM rank(s)")
h.check(os.path.isdir(os.path.join(job_dir, "checkpoints", "step-000000000020")),
        "job 1 wrote the checkpoint of step 20")
job(2, "--restart", "--set", "dem.ranks=1")
with open(os.path.join(job_dir, "run.log")) as f:
    h.check("restart from" in f.read().splitlines()[-1], "job 2 restarted from the checkpoint")

# Job 1's script again (no --restart): its wurster prepare refuses the run directory as
# wurster run does, and nothing starts.
steps_log = os.path.join(work, "srun-1003.log")  # the stand-in logs each step it starts
p = subprocess.run(["bash", os.path.join(work, "job1.sh")],
                   env=dict(env, SLURM_JOB_ID="1003", FAKE_SRUN_LOG=steps_log),
                   capture_output=True, text=True, timeout=120)
h.check(p.returncode == 2 and "exists and is not empty" in p.stderr and
        not os.path.exists(steps_log) and not os.path.exists(os.path.join(job_dir, "keys")),
        f"a fresh job into a used run directory is refused before any step: {p.stderr[-300:]}")

ref_dir = os.path.join(work, "ref")
p = h.start_run(cfg, ref_dir, "dem.ranks=1", "dem.neighbor.sort_interval=0")
out, _ = p.communicate(timeout=300)
h.check(p.returncode == 0, f"the uninterrupted run exits 0 {out[-500:]}")


def datasets(out, stem):
    found = {}
    with h5py.File(os.path.join(out, stem + ".h5"), "r") as f:
        f.visititems(lambda n, o: found.__setitem__(n, o[()])
                     if isinstance(o, h5py.Dataset) else None)
    return found


for stem in ("particles", "gas"):
    a, b = datasets(ref_dir, stem), datasets(job_dir, stem)
    differ = sorted(n for n in a if n not in b or not np.array_equal(a[n], b[n]))
    h.check(sorted(a) == sorted(b) and not differ,
            f"{stem}.h5 of the two jobs bitwise the uninterrupted run's ({differ or 'all equal'})")
with open(os.path.join(ref_dir, "exchange.csv"), "rb") as f1, \
        open(os.path.join(job_dir, "exchange.csv"), "rb") as f2:
    h.check(f1.read() == f2.read(), "exchange.csv byte for byte")
print("wurster slurm: OK")
