"""One command-line style (issue 18): every executable a user runs parses with CLI11 through
libs/cli. For each: --help and --version exit 0, --help names the program's options, the
version is the one string of all of them, an unknown option exits 2 with CLI11's message and
a pointer to --help. --set overrides a key in every mode that reads a config: wurster check,
wurster run, the coupler, and the standalone modes of dem-node, cfd-node and drying-node."""
import os
import re
import subprocess

import harness as h


def run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, timeout=120, **kw)


# (command line, options its --help must name)
programs = {
    "wurster": ([], ["run", "check", "sweep", "study", "geometry", "repair",
                     "config-reference", "keys", "slurm", "prepare"]),
    "wurster run": (["run"], ["CONFIG", "--output", "--overwrite", "--restart", "--set",
                              "--progress", "--no-progress"]),
    "wurster check": (["check"], ["CONFIG", "--set"]),
    "wurster sweep": (["sweep"], ["PRESET", "--output", "--parallel", "--set", "--vary",
                                  "--restart", "--no-compare", "--analyze-arg"]),
    "wurster study": (["study"], ["STUDY", "--output", "--parallel", "--progress-interval",
                                  "--check", "--report", "--no-plots"]),
    "wurster geometry export": (["geometry", "export"], ["CONFIG", "--set", "--output",
                                                         "--format", "--tolerance", "--max-edge"]),
    "wurster repair": (["repair"], ["RUN_DIR"]),
    "wurster config-reference": (["config-reference"], ["--format"]),
    "wurster keys": (["keys"], ["DIR"]),
    "wurster slurm": (["slurm"], ["CONFIG", "--output", "--script", "--restart", "--overwrite",
                                  "--set", "--nodes", "--ntasks-per-node", "--cpus-per-task",
                                  "--time", "--partition", "--account", "--job-name",
                                  "--sbatch", "--mpi", "--port"]),
    "wurster prepare": (["prepare"], ["CONFIG", "--output", "--run-id", "--restart",
                                      "--overwrite", "--set"]),
    "coupler": ([], ["--config", "--set", "--bind", "--run-dir", "--run-id", "--status-fd",
                     "--restart-from", "--key"]),
    "dem-node": ([], ["--connect", "--key", "--name", "--heartbeat-interval",
                      "--heartbeat-timeout", "--connect-timeout", "--no-shared-memory",
                      "--standalone", "--output", "--set"]),
    "cfd-node": ([], ["--connect", "--key", "--standalone", "--output", "--set"]),
    "drying-node": ([], ["--connect", "--key", "--standalone", "--output", "--set"]),
    "wurster-analyze": ([], ["analyze", "compare", "locate", "params"]),
    "wurster-analyze analyze": (["analyze"], ["INPUT", "--out", "--format", "--label",
                                              "--config", "--set"]),
    "wurster-drag": ([], ["--models", "--slip", "--eps-min", "--eps-max", "--points",
                          "--diameter", "--density", "--viscosity", "--param", "--out",
                          "--list"]),
}
required = {"wurster run": ["x.yaml"], "wurster check": ["x.yaml"],
            "wurster sweep": ["x.yaml", "--output", "x"], "wurster repair": ["x"], "wurster study": ["x.yaml"],
            "wurster geometry export": ["x.yaml", "--output", "x"],
            "wurster keys": ["x"], "wurster slurm": ["x.yaml"],
            "wurster prepare": ["x.yaml", "--output", "x", "--run-id", "x"], "coupler": ["--config", "x.yaml", "--bind", "ipc://x"],
            "wurster-analyze analyze": ["x", "--out", "x"]}
versions = set()
for name, (sub, options) in programs.items():
    exe = h.exe(name.split()[0])
    p = run([exe, *sub, "--help"])
    h.check(p.returncode == 0, f"{name} --help exits 0")
    missing = [o for o in options if o not in p.stdout]
    h.check(not missing, f"{name} --help names {options} (missing {missing})")
    if name.startswith("wurster ") and name != "wurster-analyze":
        h.check(f"Usage: {name} " in p.stdout, f"{name} --help shows its own usage line")
    # (with what the command requires, which CLI11 reports first when it is missing)
    p = run([exe, *sub, *required.get(name, []), "--no-such-option"])
    h.check(p.returncode == 2, f"{name} --no-such-option exits 2 (rc {p.returncode})")
    h.check("--no-such-option" in p.stderr and f"see '{name} --help'" in p.stderr,
            f"{name}: the unknown option is named, with a pointer to --help: {p.stderr!r}")
    if not sub:
        p = run([exe, "--version"])
        h.check(p.returncode == 0 and p.stdout.startswith(name + " "), f"{name} --version exits 0")
        versions.add(p.stdout.split(" ", 1)[1].strip())
h.check(len(versions) == 1, f"one version string for all: {versions}")
version = versions.pop()
with open(os.path.join(h.SOURCE, "CMakeLists.txt")) as f:
    project = re.search(r"project\(wurster VERSION ([0-9.]+)", f.read()).group(1)
h.check(version.startswith(project), f"the version {version!r} is the project's ({project})")
h.check(run([h.exe("dem-node"), "--help"]).stdout.count("--standalone") >= 1,
        "dem-node --help lists --standalone")

# --set in every mode that reads a config.
work = h.tmpdir("cli")
cfg = h.test_config("tube-spray.yaml")  # run.end_time 0.5, output every 0.01 s
p = run([h.exe("wurster"), "check", cfg, "--set", "run.end_time=0.25"])
h.check(p.returncode == 0 and "end_time: 0.25" in p.stdout, "wurster check --set overrides a key")
bad = os.path.join(work, "run-bad")
p = run([h.exe("wurster"), "run", cfg, "--output", bad, "--set", "run.end_time=-1"])
h.check(p.returncode == 2 and "run.end_time" in p.stderr and "-1" in p.stderr
        and not os.path.exists(bad),
        "wurster run --set: a bad override is refused naming the key, nothing started")
p = run([h.exe("coupler"), "--config", cfg, "--bind", "ipc://" + os.path.join(work, "c.sock"),
         "--run-dir", os.path.join(work, "coupler"), "--set", "run.coupling_dt=-1"])
h.check(p.returncode == 2 and "run.coupling_dt" in p.stderr,
        "coupler --set: the override is read (a bad one refused naming the key)")

# dem-node --standalone: four pellets on a floor, the end time and name overridden.
dem_cfg = os.path.join(work, "dem.yaml")
with open(dem_cfg, "w") as f:
    f.write("""run: {name: four, end_time: 0.004, coupling_dt: 1.0e-3, output_interval: 1.0e-3}
grid: {lower: [-0.01, -0.01, 0.0], upper: [0.01, 0.01, 0.02]}
dem:
  substeps: 200
  threads: 1
  max_impact_speed: 1.0
  insertion:
    model: lattice
    lattice: {count: [2, 2, 1], origin: [-0.002, -0.002, 0.002], spacing: [0.004, 0.004, 0.004]}
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
""")
out = os.path.join(work, "dem")
p = run([h.exe("dem-node"), "--standalone", dem_cfg, "--output", out,
         "--set", "run.end_time=0.002", "--set", "run.name=overridden"])
with open(os.path.join(out, "config.resolved.yaml")) as f:
    resolved = f.read()
h.check(p.returncode == 0 and "end_time: 0.002" in resolved and "name: overridden" in resolved,
        "dem-node --standalone --set overrides keys")

# cfd-node --standalone: prescribed gas; 2 output times instead of the file's 4.
cfd_cfg = os.path.join(work, "cfd.yaml")
with open(cfd_cfg, "w") as f:
    f.write("""run: {end_time: 0.004, coupling_dt: 1.0e-3, output_interval: 1.0e-3}
grid: {lower: [-0.05, -0.05, 0.0], upper: [0.05, 0.05, 0.2], cells: [2, 2, 2]}
cfd: {backend: prescribed, prescribed: {velocity: [0.0, 0.0, 1.5]}}
""")
p = run([h.exe("cfd-node"), "--standalone", cfd_cfg, "--output", os.path.join(work, "cfd"),
         "--set", "run.end_time=0.002"])
h.check(p.returncode == 0 and p.stderr.count("cfd-node: t = ") == 2,
        f"cfd-node --standalone --set overrides the end time: {p.stderr!r}")

# drying-node --standalone: rows at 0, 0.005 and 0.01 s instead of every 0.01 s to 0.5 s.
csv_path = os.path.join(work, "drying", "drying.csv")
p = run([h.exe("drying-node"), "--standalone", cfg, "--output", os.path.join(work, "drying"),
         "--set", "run.end_time=0.01", "--set", "run.output_interval=0.005"])
with open(csv_path) as f:
    times = sorted({float(l.split(",")[0]) for l in list(f)[1:]})
h.check(p.returncode == 0 and times == [0.0, 0.005, 0.01],
        f"drying-node --standalone --set overrides keys (times {times})")
