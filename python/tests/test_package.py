"""The Python package (issue 18 item 2), installed as a user would and used on a fresh run.

1. `pip install --no-build-isolation ./python` into a fresh virtual environment (with the
   system's numpy/h5py/matplotlib visible, no network), then everything below runs in
   that environment's interpreter, so the installed package is what is tested.
2. A short run of the quickstart (0.1 s, spray and drying on) and its wurster-analyze
   report.
3. load_run: frames, particles and gas fields equal what h5py reads from the files
   directly; repr names the run; pandas table of the same values.
4. to_pept / from_pept: the trajectories round-trip (ms/mm and back, to the 1e-6 mm the
   CSV keeps); a file with two labels gives two tracers; wurster-analyze reads the
   exported file as PEPT input.
5. wurster-plots writes the six figures, each a real PNG of a few kB or more."""
import os
import shutil
import subprocess
import sys
import tempfile
import textwrap

sys.path.insert(0, os.path.join(os.environ["WURSTER_SOURCE"], "tests", "integration"))
import harness as h  # noqa: E402

src = os.environ["WURSTER_SOURCE"]
tmp = h.tmpdir("python")
venv = os.path.join(tmp, "venv")
r = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", venv],
                   capture_output=True, text=True)
h.check(r.returncode == 0, f"venv created\n{r.stderr}")
py = os.path.join(venv, "bin", "python")
# From a copy: pip builds in the source folder (build/, *.egg-info), which must stay clean.
pkg = os.path.join(tmp, "python-src")
shutil.copytree(os.path.join(src, "python"), pkg,
                ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
r = subprocess.run([py, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--no-index",
                    pkg], capture_output=True, text=True, cwd=tmp)
print(r.stdout[-800:], r.stderr[-800:])
h.check(r.returncode == 0, "pip install ./python into the venv")

run_dir = os.path.join(tmp, "run")
p = h.start_run(h.config("default.yaml"), run_dir, "run.end_time=0.1")
log, _ = p.communicate(timeout=600)
h.check(p.returncode == 0, f"a 0.1 s quickstart ran\n{log[-1500:]}")
report = os.path.join(tmp, "report")
a = subprocess.run([h.exe("wurster-analyze"), "analyze", run_dir, "--out", report,
                    "--set", "geometry.bed_surface_mm=30"], capture_output=True, text=True)
h.check(a.returncode == 0, f"wurster-analyze on the run\n{a.stderr[-800:]}")

check = textwrap.dedent(f"""
    import os, sys
    import h5py, numpy as np
    import wurster
    assert os.path.dirname(wurster.__file__).startswith({venv!r}), wurster.__file__
    run_dir, report, tmp = {run_dir!r}, {report!r}, {tmp!r}
    r = wurster.load_run(run_dir)
    print(r)
    assert "quickstart" in repr(r) and "2830 particles" in repr(r), repr(r)
    with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f:
        assert np.array_equal(r.frames["time"], f["frames/time"][:])
        k = 5
        o, c = f["frames/offset"][k], f["frames/count"][k]
        ids = f["particles/id"][o:o + c]
        order = np.argsort(ids)
        p = r.particles(k)
        for name in ("position", "temperature", "liquid_mass", "coating_mass"):
            assert np.array_equal(p[name], f["particles"][name][o:o + c][order]), name
    with h5py.File(os.path.join(run_dir, "gas.h5"), "r") as g:
        gas = r.gas(-1)
        for name in r.gas_fields:
            assert np.array_equal(gas[name], g["fields"][name][-1]), name
    assert r.grid["cells"] == [15, 15, 22], r.grid
    assert r.balances is not None and len(r.balances["time_s"]) == r.n_frames
    df = r.particles(k, as_frame=True)
    assert np.array_equal(df["position_z"].to_numpy(), p["position"][:, 2])
    # PEPT: three tracers out and back
    arr = wurster.to_pept(r, os.path.join(tmp, "tracers.csv"), ids=[3, 10, 42])
    assert arr.shape == (3 * r.n_frames, 6), arr.shape
    back = wurster.from_pept(os.path.join(tmp, "tracers.csv"))
    assert sorted(back) == [3, 10, 42], sorted(back)
    t, want, pos = r.trajectories("position", [3, 10, 42])
    for j, lab in enumerate([3, 10, 42]):
        assert np.allclose(back[lab]["t"], t, atol=1e-9)
        # the CSV keeps 1e-6 mm: 1e-9 m
        assert np.allclose(back[lab]["position"], pos[:, j], atol=1.01e-9), lab
    # one tracer alone, headerless, analysed by wurster-analyze as PEPT
    single = arr[arr[:, 5] == 10][:, :5]
    np.savetxt(os.path.join(tmp, "one.csv"), single, delimiter=",", fmt="%.6f")
    one = wurster.from_pept(os.path.join(tmp, "one.csv"))
    assert list(one) == [0] and len(one[0]["t"]) == r.n_frames
    from wurster.plots import make_all
    out = make_all(run_dir, report, os.path.join(tmp, "plots"))
    assert sorted(out) == ["coating", "ctd", "gas", "pellets", "residence", "spray"], sorted(out)
    for name, path in out.items():
        with open(path, "rb") as f:
            head = f.read(8)
        assert head == b"\\x89PNG\\r\\n\\x1a\\n" and os.path.getsize(path) > 5000, (name, os.path.getsize(path))
    print("python package: load_run, PEPT round trip and six plots ok")
""")
r = subprocess.run([py, "-c", check], capture_output=True, text=True, cwd=tmp)
print(r.stdout[-2000:], r.stderr[-3000:])
h.check(r.returncode == 0, "the installed package reads the run, converts PEPT and plots")

a = subprocess.run([h.exe("wurster-analyze"), "analyze", os.path.join(tmp, "one.csv"), "--out",
                    os.path.join(tmp, "pept-report"), "--set", "geometry.bed_surface_mm=30",
                    "--set", "geometry.tube_diameter_mm=25", "--set", "geometry.tube_length_mm=75",
                    "--set", "geometry.spray_height_mm=25"],
                   capture_output=True, text=True)
print(a.stdout[-600:], a.stderr[-600:])
h.check(a.returncode == 0 and "1 particle(s)" in a.stdout,
        "wurster-analyze reads the exported tracer as a PEPT file (one tracer)")
r = subprocess.run([os.path.join(venv, "bin", "wurster-plots"), "--help"], capture_output=True, text=True)
h.check(r.returncode == 0 and "RUN_DIR" in r.stdout.upper(), "the wurster-plots entry point is installed")
