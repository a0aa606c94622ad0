"""Installable (issue 18 item 6): `cmake --install` of this build into a fresh prefix, then
a user's session that knows nothing of the source tree: the installed `wurster` runs the
installed quickstart preset (cut to 20 ms) from another folder with its installed siblings,
the installed Python package (PYTHONPATH to the prefix's dist-packages) loads the run, and
the installed wurster-plots answers --help."""
import glob
import os
import subprocess

import harness as h

build = os.path.dirname(os.environ["WURSTER_BIN"])
prefix = os.path.join(h.tmpdir("install"), "prefix")
r = subprocess.run(["cmake", "--install", build, "--prefix", prefix], capture_output=True, text=True)
print(r.stdout[-600:], r.stderr[-600:])
h.check(r.returncode == 0, "cmake --install into a fresh prefix")
for exe in ("wurster", "coupler", "dem-node", "cfd-node", "drying-node", "wurster-analyze",
            "wurster-drag", "wurster-plots"):
    h.check(os.access(os.path.join(prefix, "bin", exe), os.X_OK), f"bin/{exe} installed")
preset = os.path.join(prefix, "share", "wurster", "configs", "default.yaml")
h.check(os.path.exists(preset), "the presets are in share/wurster/configs")
site = glob.glob(os.path.join(prefix, "lib", "python3*", "*-packages"))
h.check(len(site) == 1 and os.path.exists(os.path.join(site[0], "wurster", "__init__.py")),
        f"the Python package is in the prefix ({site})")

work = h.tmpdir("install-user")
env = {k: v for k, v in os.environ.items() if k not in ("WURSTER_BIN", "WURSTER_SOURCE")}
env["PATH"] = os.path.join(prefix, "bin") + os.pathsep + env.get("PATH", "")
env["PYTHONPATH"] = site[0]
r = subprocess.run(["wurster", "run", preset, "--output", "qs", "--no-progress", "--set",
                    "run.end_time=0.02"], capture_output=True, text=True, cwd=work, env=env,
                   timeout=300)
print(r.stdout[-800:], r.stderr[-800:])
h.check(r.returncode == 0, "the installed wurster runs the installed preset")
r = subprocess.run(["/usr/bin/python3", "-c",
                    "import wurster, sys; r = wurster.load_run('qs'); print(r); "
                    "sys.exit(0 if r.n_frames == 3 and wurster.__file__.startswith(sys.argv[1]) else 1)",
                    prefix], capture_output=True, text=True, cwd=work, env=env)
print(r.stdout[-400:], r.stderr[-800:])
h.check(r.returncode == 0, "the installed Python package loads the run (3 frames)")
r = subprocess.run(["wurster-plots", "--help"], capture_output=True, text=True, cwd=work, env=env)
h.check(r.returncode == 0 and "RUN_DIR" in r.stdout, "the installed wurster-plots runs")
