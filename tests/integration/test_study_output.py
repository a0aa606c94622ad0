"""The output settings of the shipped studies (configs/studies/*.yaml, their run.output.*
keys; docs/studies.md, "Disk") give the frames the analysis needs and nothing more: a
study whose runs take the `set` of base-case.yaml and of drag-laws.yaml on a short case
(tests/integration/configs/packed-bed.yaml, 0.2 s) at the presets' run.output_interval
(configs/strea1/base.yaml) writes
- particles.h5: a frame every output interval from 0, float32 and gzipped, velocities only
  where the study keeps them (base-case: yes, drag-laws: no);
- gas.h5: a frame every run.output.gas_interval from 0, only the fields the study names,
  float32;
and wurster study analyses both runs (status done in comparison.csv): the analysis needs
no velocity."""
import csv
import os
import subprocess

import h5py
import numpy as np
import yaml

import harness as h

wurster = h.exe("wurster")
studies = os.path.join(h.SOURCE, "configs", "studies")
case = h.test_config("packed-bed.yaml")
END = 0.2
with open(os.path.join(h.SOURCE, "configs", "strea1", "base.yaml")) as f:
    output_interval = float(yaml.safe_load(f)["run"]["output_interval"])


def shipped_output(name):
    """The run.output.* keys of configs/studies/<name>.yaml's defaults."""
    with open(os.path.join(studies, name + ".yaml")) as f:
        s = yaml.safe_load(f)
    keys = {k: v for k, v in s["defaults"]["set"].items() if k.startswith("run.output")}
    h.check(len(keys) >= 4, f"{name}.yaml sets the run.output keys ({sorted(keys)})")
    return keys


shipped = {name: shipped_output(name) for name in ("base-case", "drag-laws")}
tmp = h.tmpdir("study-output")
study = os.path.join(tmp, "output.yaml")
runs = []
for name, keys in shipped.items():
    sets = dict(keys)
    sets["run.output_interval"] = output_interval
    runs.append({"name": "as-" + name, "preset": case, "bed": "none", "end_time": END, "set": sets})
with open(study, "w") as f:
    yaml.safe_dump({"name": "output", "parallel": 1, "runs": runs}, f)
out = os.path.join(tmp, "out")
p = subprocess.run([wurster, "study", study, "--output", out, "--no-plots"], capture_output=True,
                   text=True, timeout=600)
print(f"rc={p.returncode}\n{p.stderr[-3000:]}")
h.check(p.returncode == 0, "the study with the shipped output settings exited 0")

particle_times = np.arange(0, round(END / output_interval) + 1) * output_interval
for name, keys in shipped.items():
    run_dir = os.path.join(out, "runs", "as-" + name)
    gas_every = float(keys["run.output.gas_interval"])
    fields = sorted(x.strip().split(".", 1)[1] for x in keys["run.output.fields"].split(",")
                    if x.strip().startswith("gas."))
    velocity = keys.get("run.output.particle_velocity", True) not in (False, "false")
    with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f:
        t = f["frames/time"][:]
        # Frame times are step * coupling_dt: equal to k * interval up to round-off.
        h.check(len(t) == len(particle_times) and np.allclose(t, particle_times, atol=1e-12),
                f"{name}: {len(t)} particle frames, one every {output_interval} s from 0")
        names = sorted(f["particles"])
        want = sorted(["id", "position", "diameter"] + (["velocity"] if velocity else []))
        h.check(names == want, f"{name}: particles.h5 holds {names} (velocity: {velocity})")
        h.check(all(f["particles"][n].dtype == np.float32 and f["particles"][n].compression == "gzip"
                    for n in names if n != "id"), f"{name}: float32, gzipped particle arrays")
    with h5py.File(os.path.join(run_dir, "gas.h5"), "r") as f:
        g = f["frames/time"][:]
        gas_times = np.arange(0, round(END / gas_every) + 1) * gas_every
        h.check(len(g) == len(gas_times) and np.allclose(g, gas_times, atol=1e-12),
                f"{name}: gas frames at {list(g)} s, one every {gas_every} s from 0")
        h.check(sorted(f["fields"]) == fields and
                all(f["fields"][n].dtype == np.float32 for n in f["fields"]),
                f"{name}: gas.h5 holds {sorted(f['fields'])} as float32")
with open(os.path.join(out, "comparison.csv")) as f:
    rows = {r["run"]: r for r in csv.DictReader(f)}
for name in shipped:
    r = rows.get("as-" + name, {})
    h.check(r.get("status") == "done" and abs(float(r.get("simulated_s") or 0) - END) < 1e-9,
            f"as-{name}: analysed, done at {END} s ({r.get('status')})")
