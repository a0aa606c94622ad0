"""Helpers for the integration tests: they start the real executables as a user would,
on loopback or ipc endpoints of their own, and wait on conditions with deadlines."""
import atexit
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

BIN = os.environ.get("WURSTER_BIN", "")
SOURCE = os.environ.get("WURSTER_SOURCE", os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))


def exe(name):
    path = os.path.join(BIN, name)
    if not os.path.exists(path):
        sys.exit(f"missing executable {path}; set WURSTER_BIN")
    return path


def config(name):
    return os.path.join(SOURCE, "configs", name)


def test_config(name):
    """A config of the tests themselves (tests/integration/configs)."""
    return os.path.join(SOURCE, "tests", "integration", "configs", name)


_failed = False
_tmpdirs = []


def _note_uncaught(kind, value, tb):
    global _failed
    _failed = True
    sys.__excepthook__(kind, value, tb)


sys.excepthook = _note_uncaught


@atexit.register
def _remove_tmpdirs():
    """Run directories of a passing test are removed: a full suite writes several GB (every
    run writes HDF5 fields and checkpoints) and CI machines have little disk. A failing test
    keeps its directories for inspection, as does WURSTER_KEEP_TMP=1."""
    if _failed or os.environ.get("WURSTER_KEEP_TMP"):
        if _tmpdirs:
            print("kept run directories:", " ".join(_tmpdirs))
        return
    for d in _tmpdirs:
        shutil.rmtree(d, ignore_errors=True)


def fail(msg):
    global _failed
    _failed = True
    print("FAIL:", msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)
    print("ok:", msg)


def wait_until(pred, timeout, what, poll=0.02):
    """Waits until pred() is true; fails naming `what` after `timeout` seconds."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        value = pred()
        if value:
            return value
        time.sleep(poll)
    fail(f"timed out after {timeout} s waiting for {what}")


def tmpdir(prefix):
    d = tempfile.mkdtemp(prefix=f"wurster-{prefix}-")
    _tmpdirs.append(d)
    return d


def mpirun_prefix(ranks, yield_when_idle=True):
    """The mpirun command line that starts `ranks` ranks of a program on this host, as the
    rank tests run them: oversubscribed ranks yield while they wait (yield_when_idle=False
    for dem-node, whose ranks sleep while they wait, as the launcher starts them); no
    single-copy (CMA) transfers, which containers often forbid (ptrace rules); as root,
    allowed."""
    pre = [shutil.which("mpirun"), "-np", str(ranks), "--oversubscribe", "--bind-to", "none",
           "--mca", "mpi_yield_when_idle", "1" if yield_when_idle else "0",
           "--mca", "btl_vader_single_copy_mechanism", "none"]
    if os.geteuid() == 0:
        pre.append("--allow-run-as-root")
    return pre


# WURSTER_DEM_RANKS=N: every run of the script divides its DEM over N MPI ranks
# (dem.ranks, docs/parallel-dem.md): the ranked variants of the coupled verification tests
# (tests/CMakeLists.txt). Without mpirun such a test is skipped (77).
DEM_RANKS = int(os.environ.get("WURSTER_DEM_RANKS", "1"))
if DEM_RANKS > 1 and shutil.which("mpirun") is None:
    print("SKIP: WURSTER_DEM_RANKS set but mpirun not found (Debian package openmpi-bin)")
    sys.exit(77)
# WURSTER_CFD_RANKS=N: the same for the gas solver (cfd.ranks, docs/parallel-cfd.md): every
# run's cfd-node on N MPI ranks, each exchanging its own z-planes with the coupler.
CFD_RANKS = int(os.environ.get("WURSTER_CFD_RANKS", "1"))
if CFD_RANKS > 1 and shutil.which("mpirun") is None:
    print("SKIP: WURSTER_CFD_RANKS set but mpirun not found (Debian package openmpi-bin)")
    sys.exit(77)


def start_run(cfg, out, *sets, extra=(), restart=False):
    # The suite runs with the balances strict (issue 15 item 2): a run with drying whose
    # solvent or energy balance does not close stops with an error. restart: continue the
    # run in `out` from its latest checkpoint (--restart) instead of starting it afresh.
    args = [exe("wurster"), "run", cfg, "--output", out,
            "--restart" if restart else "--overwrite", "--no-progress",
            "--set", "run.strict_balances=true"]
    if DEM_RANKS > 1:
        args += ["--set", f"dem.ranks={DEM_RANKS}"]
    if CFD_RANKS > 1:
        args += ["--set", f"cfd.ranks={CFD_RANKS}"]
    for s in sets:
        args += ["--set", s]
    args += list(extra)
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def dem_backend(name="native"):
    """The run overrides for dem.backend = name (native, the default: none). Exits 77
    (ctest: skipped) for liggghts when the build has no LIGGGHTS backend
    (tests/CMakeLists.txt passes WURSTER_HAVE_LIGGGHTS)."""
    if name == "liggghts" and os.environ.get("WURSTER_HAVE_LIGGGHTS") != "ON":
        print("skipped: this build has no LIGGGHTS backend (libliggghts-dev was not found "
              "at build time)")
        sys.exit(77)
    return [] if name == "native" else [f"dem.backend={name}"]


def started_pids(out):
    """Process ids the launcher wrote to run.log: {name: pid}."""
    try:
        with open(os.path.join(out, "run.log")) as f:
            text = f.read()
    except OSError:
        return {}
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"([a-z-]+) \(pid (\d+)\)", text)}


def progress_step(out):
    """Last coupling step the launcher logged as progress, or -1."""
    try:
        with open(os.path.join(out, "run.log")) as f:
            steps = re.findall(r"step (\d+),", f.read())
    except OSError:
        return -1
    return int(steps[-1]) if steps else -1


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie is dead for our purposes (its parent has not reaped it yet).
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[1].split()[0] != "Z"
    except OSError:
        return False


def read_h5(out):
    """Opens particles.h5 like a user would (h5py) and returns (times, velocity rows)."""
    import h5py  # Debian's python3-h5py
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        times = f["frames/time"][:]
        counts = f["frames/count"][:]
        offsets = f["frames/offset"][:]
        vel = f["particles/velocity"][:]
        pos = f["particles/position"][:]
    return times, counts, offsets, vel, pos


def xmf_frames(out):
    with open(os.path.join(out, "particles.xmf")) as f:
        return len(re.findall(r"<Time Value=", f.read()))


def xmf_frames_or_zero(out, stem="particles"):
    """Frames the writer's .xmf lists now (0 before it exists); it is replaced atomically."""
    try:
        with open(os.path.join(out, stem + ".xmf")) as f:
            return len(re.findall(r"<Time Value=", f.read()))
    except OSError:
        return 0
