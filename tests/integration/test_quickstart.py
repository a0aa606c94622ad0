"""The quickstart (configs/default.yaml, scripts/quickstart.sh; issue 8 item 2), cut short:
all four processes start on the small coater (vessel walls, fv grid with the vessel
blocked, spray and drying on), run END_TIME simulated seconds, and write a ParaView-ready
run directory; wurster-analyze then takes the vessel from the run's resolved config and
writes its report. The full-length run (3 s, a few minutes) is what the README's first
command does; here CI checks that it starts and that its outputs are complete.

Pellet energy (issue 15): over 1 s the spray wets a few hundred pellets; no pellet is ever
colder than the lowest wet bulb of any gas cell it could have seen so far (the model's wet
bulb with Nu = Sh, the lowest it gives; running minimum over the frames and the open cells,
and the initial temperature) minus 0.5 K, nor hotter than the inlet air; the run's balances
close (run.strict_balances, set by the harness, stops the run otherwise, and the last rows
are checked here too). Before the fix, pellets whose cells were solid cooled to 213 K.
A per-pellet bound against the gas of its own cell does not hold for moving pellets: a wet
pellet carried up the tube in 0.05 s keeps the temperature of the cool bed (thermal time
constant ~ seconds); tests/integration/test_pellet_energy.py checks that one for pellets
at rest.

Usage: test_quickstart.py [END_TIME] (default 1 s = 1000 coupling steps). The bed surface
is given (--set geometry.bed_surface_mm=30, which also checks that --set overrides the run's
vessel); the automatic one needs a settled bed."""
import csv
import os
import subprocess
import sys

import h5py
import numpy as np

import harness as h
from psychro import wet_bulb

end_time = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
out = h.tmpdir("quickstart")
run_dir = os.path.join(out, "run")
p = h.start_run(h.config("default.yaml"), run_dir, f"run.end_time={end_time}")
log, _ = p.communicate(timeout=600)
print(log[-2000:])
h.check(p.returncode == 0, "the quickstart run exited 0")
for name in ("particles.h5", "particles.xmf", "particles.xdmf.h5", "gas.h5", "gas.xmf",
             "gas.xdmf.h5", "coating.csv",
             "balances.csv", "timings.csv", "config.resolved.yaml"):
    h.check(os.path.exists(os.path.join(run_dir, name)), f"run directory has {name}")
with open(os.path.join(run_dir, "config.resolved.yaml")) as f:
    resolved = f.read()
# The parallel scheme gives DEM and fv each half of the cores (runconfig implied values).
cores = os.cpu_count() or 1
h.check(f"threads: {max(1, cores // 2)} " in resolved, "dem.threads is half of the cores")
with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f:
    frames = len(f["frames/time"])
    count = int(f["frames/count"][-1])
    t_last = float(f["frames/time"][-1])
# 60 g of 3 mm pellets of 1500 kg/m3: 60e-3 / (1500 pi 0.003^3 / 6) = 2829.4, and the fill
# stops at the first pellet that reaches the mass.
h.check(count == 2830, f"2830 pellets in the last frame (got {count})")
h.check(abs(t_last - end_time) < 1e-9, f"last frame at the end time ({t_last} s)")
h.check(frames == round(end_time / 0.01) + 1, f"one frame per 0.01 s plus the first ({frames})")

T_IN, T_0 = 333.15, 293.15  # cfd.fv.inlet_temperature, drying.initial_temperature
with h5py.File(os.path.join(run_dir, "particles.h5"), "r") as f, \
        h5py.File(os.path.join(run_dir, "gas.h5"), "r") as g:
    off, cnt = f["frames/offset"][:], f["frames/count"][:]
    tg_all = g["fields/temperature"][:]
    yg_all = g["fields/vapour_fraction"][:]
    # Solid cells hold no gas: leave them out of the wet-bulb minimum.
    open_cells = g["blocked"][:] == 0
    floor = T_0
    wet_count = 0
    for k in range(len(off)):
        wb = wet_bulb(tg_all[k][open_cells], yg_all[k][open_cells])
        floor = min(floor, float(wb.min()))
        tp = f["particles/temperature"][off[k]:off[k] + cnt[k]]
        liq = f["particles/liquid_mass"][off[k]:off[k] + cnt[k]]
        wet_count = max(wet_count, int(np.sum(liq > 0)))
        if not (tp.min() >= floor - 0.5 and tp.max() <= T_IN + 1e-9):
            h.fail(f"frame {k}: pellets from {tp.min():.2f} to {tp.max():.2f} K; allowed "
                   f"{floor - 0.5:.2f} (lowest wet bulb so far - 0.5 K) to {T_IN} K")
h.check(wet_count > 100, f"the spray wet {wet_count} pellets (the bound is tested on wet ones)")
h.check(True, f"every frame: pellets within [{floor - 0.5:.2f}, {T_IN}] K (last frame "
        f"{tp.min():.2f}-{tp.max():.2f} K)")
with open(os.path.join(run_dir, "balances.csv")) as f:
    last = {k: float(v) for k, v in list(csv.DictReader(f))[-1].items()}
for res, scale in (("global_solvent_residual_kg", "solvent_deposited_kg"),
                   ("global_energy_residual_J", "inlet_enthalpy_J")):
    # run.balance_tolerance's default (1e-6 of the throughput): see its doc.
    h.check(abs(last[res]) <= 1e-6 * abs(last[scale]),
            f"{res} {last[res]:.3e} within 1e-6 of {scale} {last[scale]:.3e}")

# Momentum (Newton's third law): with the preset's coupling.interpolation: mapping the drag
# the pellets receive is the momentum the gas gives up through the cell terms, every frame
# (exchange.csv; docs/coupler.md, "The gas at a pellet"). 1e-9 of the drag: round-off of
# sums over 2,830 pellets and the cells (trilinear weights gave 5.7 % on average here).
with open(os.path.join(run_dir, "exchange.csv")) as f:
    ex = list(csv.DictReader(f))[1:]
gap = max(abs(float(r[f"drag_on_particles_{a}_N"]) - float(r[f"from_gas_{a}_N"]))
          / max(abs(float(r["from_gas_z_N"])), 1e-12) for r in ex for a in "xyz")
h.check(len(ex) > 10 and gap < 1e-9,
        f"the pellets' drag is the gas's loss in each of {len(ex)} frames (largest gap {gap:.1e} of the drag)")
with open(os.path.join(run_dir, "run.log")) as f:
    h.check("Newton's third law" not in f.read(), "no third-law warning in run.log")
# The coupler checks it in every run and says so once: the same coater with trilinear
# weights (their stencil reaches across the tube wall and into the vessel's solid cells) for 0.05 s.
tri_dir = os.path.join(out, "trilinear")
p = h.start_run(h.config("default.yaml"), tri_dir, "run.end_time=0.05", "coupling.interpolation=trilinear")
log, _ = p.communicate(timeout=600)
with open(os.path.join(tri_dir, "run.log")) as f:
    warned = [ln for ln in f if "Newton's third law" in ln]
h.check(p.returncode == 0 and len(warned) == 1 and "'mapping' makes the two equal" in warned[0],
        f"with trilinear weights run.log has one third-law warning ({warned[:1]})")

# The solver phase timings (issue 14): dem-node and cfd-node report each step's phase
# seconds beside its busy time, the coupler sums them into timings.csv as ROLE.PHASE rows.
# A phase is timed inside the node's handling of the request, which busy_seconds covers,
# so per role the phases sum to at most the busy time; 1e-6 s allows the CSV's 6
# significant digits (totals of order 10 s). A run without a restart has one segment.
with open(os.path.join(run_dir, "timings.csv")) as f:
    rows = list(csv.DictReader(f))
h.check(rows and set(rows[0]) == {"part", "wall_s", "segment_s"},
        "timings.csv has the columns part, wall_s, segment_s")
parts = {r["part"]: float(r["wall_s"]) for r in rows}
h.check(all(float(r["wall_s"]) == float(r["segment_s"]) for r in rows),
        "without a restart the segment is the whole run")
for role in ("dem", "cfd"):
    phases = {k: v for k, v in parts.items() if k.startswith(role + ".")}
    busy = parts[role + "_busy"]
    h.check(phases and all(v >= 0 for v in phases.values()) and sum(phases.values()) > 0,
            f"{role}-node's phases arrived: {phases}")
    h.check(sum(phases.values()) <= busy + 1e-6,
            f"{role}: phases sum {sum(phases.values()):.4f} s <= busy {busy:.4f} s")

report = os.path.join(out, "report")
a = subprocess.run([h.exe("wurster-analyze"), "analyze", run_dir, "--out", report,
                    "--set", "geometry.bed_surface_mm=30"],
                   capture_output=True, text=True, timeout=300)
print(a.stdout[-1500:], a.stderr[-1500:])
h.check(a.returncode == 0, "wurster-analyze exited 0")
h.check("tube 25 mm x 75 mm at a 15 mm gap" in a.stdout,
        "the analysis took the half-scale vessel from the run's resolved config")
for name in ("index.html", "summary.csv", "ctd.svg", "rtd.svg", "growth.csv"):
    h.check(os.path.exists(os.path.join(report, name)), f"report has {name}")
h.check("bed surface 30.0" in a.stdout, "the --set bed surface overrides the run's automatic one")
