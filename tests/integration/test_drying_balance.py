"""Spray and drying through the real processes (tests/integration/configs/tube-spray.yaml: film model, 18 g/min
of 6 % HPMC in water): the solution sprayed equals the spray rate times the time, all of
it lands on pellets or is counted as overspray, and the solvent balance closes:
initial liquid + solvent deposited = liquid on pellets + vapour released. The pellets start
wet (drying.film.initial_liquid 2 %): the coupler counts that liquid from what drying-node
reports in its Ready and the first particles' masses. The coating on the pellets is the
polymer fraction of what was deposited, and particles.h5 holds it.
The bookkeeping is exact in the model, so the tolerances are round-off of sums over
~1e5 particle-steps (1e-9 relative), far tighter than the 0.1 % of the issue."""
import csv
import math
import os

import harness as h

out = h.tmpdir("drying")
p = h.start_run(h.test_config("tube-spray.yaml"), out, "run.end_time=0.3",
                "drying.film.initial_liquid=0.02")
log, _ = p.communicate(timeout=300)
print(log)
h.check(p.returncode == 0, "coupled drying run exited 0")
with open(os.path.join(out, "balances.csv")) as f:
    rows = list(csv.DictReader(f))
last = {k: float(v) for k, v in rows[-1].items()}
t = last["time_s"]
rate = 18e-3 / 60  # kg/s of solution, drying.spray.rate in tube-spray.yaml
h.check(abs(last["solution_sprayed_kg"] - rate * t) < 1e-9 * rate * t,
        f"sprayed {last['solution_sprayed_kg']:.6e} kg = rate x time {rate * t:.6e} kg")
h.check(last["solution_deposited_kg"] > 0, f"pellets received {last['solution_deposited_kg']:.3e} kg")
# 216 pellets of 1.75 mm, 1500 kg/m3 (tube-spray.yaml), 0.02 kg of water per kg: a sum of
# 216 equal terms, exact to round-off (1e-12 relative).
wet = 0.02 * 216 * 1500.0 * math.pi / 6 * 1.75e-3 ** 3
h.check(abs(last["initial_liquid_kg"] - wet) < 1e-12 * wet,
        f"initial liquid {last['initial_liquid_kg']:.6e} kg = 2 % of the pellets {wet:.6e} kg")
solvent = last["initial_liquid_kg"] + last["solvent_deposited_kg"]
residual = solvent - (last["liquid_on_pellets_kg"] + last["vapour_released_kg"])
h.check(abs(residual) < 1e-9 * solvent, f"solvent balance closes: residual {residual:.2e} kg of {solvent:.3e}")
h.check(last["vapour_released_kg"] > 0, f"pellets dried: {last['vapour_released_kg']:.3e} kg evaporated")
h.check(abs(last["coating_on_pellets_kg"] - 0.06 * last["solution_deposited_kg"])
        < 1e-9 * last["coating_on_pellets_kg"], "coating = polymer fraction x deposited")
import h5py  # Debian's python3-h5py
with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
    o, c = f["frames/offset"][-1], f["frames/count"][-1]
    coating = f["particles/coating_mass"][o:o + c].sum()
h.check(abs(coating - last["coating_on_pellets_kg"]) < 1e-9 * coating,
        f"particles.h5 coating_mass sums to the balance ({coating:.4e} kg)")
