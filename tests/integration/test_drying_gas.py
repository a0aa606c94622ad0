"""Two-way heat and vapour exchange through the real processes (issue 6 items 4 and 6): a
dense wet bed of 2,048 pellets (1.75 mm, 2 % water, 64 per 7 mm coupling cell) resting in
a 28 mm duct, with air at 60 degC rising through it at 0.5 m/s superficial (below U_mf),
sprayed from below with 0.5 g/min of 6 % HPMC solution, fv gas with T and Y, 2 ms coupling
steps. The gas-pellet thermal relaxation time in the bed, eps rho c_p V / sum hA, is
~1 ms, shorter than the step: the explicit source of the first attempt overshot here.

Checks:
 - the gas never gets colder than the coldest pellet (bounded, no overshoot);
 - global balances through cfd-node's GasBalance (balances.csv): solvent sprayed + initial
   = on pellets + in the gas + out of the outlet; the same for energy; and what the pellets
   gave equals what the gas received (vapour and heat);
 - in and above the spray zone the gas is cooler and more humid than the inlet air, and at
   the outlet its sensible-heat loss matches the latent heat of the vapour it carries plus
   the heating of the pellets (steady-flow energy equation, computed from gas.h5 and
   particles.h5 rather than from the balance file)."""
import csv
import math
import os

import harness as h

CONFIG = """
run: {name: drying-gas, end_time: 0.2, coupling_dt: 2.0e-3, output_interval: 0.02}
gas: {density: 1.0595, viscosity: 1.999e-5, conductivity: 0.0288, heat_capacity: 1007.0}
grid: {lower: [-0.014, -0.014, 0.0], upper: [0.014, 0.014, 0.084], cells: [4, 4, 12]}
dem:
  substeps: 50
  insertion:
    model: lattice
    lattice: {count: [16, 16, 8], origin: [-0.013125, -0.013125, 0.000875],
              spacing: [1.75e-3, 1.75e-3, 1.75e-3]}
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e6, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-0.014, -0.014, 0.0], upper: [0.014, 0.014, 0.084]}
cfd:
  backend: fv
  fv:
    temperature: 333.15
    inlet_temperature: 333.15
    inlet_1: {flow_rate: 1.4112, inner_radius: 0.0, outer_radius: 0.03}
coupling: {drag: {model: gidaspow}}
drying:
  enabled: true
  model: film
  initial_temperature: 292.30
  film: {solvent: water, initial_liquid: 0.02}
  spray: {rate: 0.5, polymer_fraction: 0.06}
"""
T_IN = 333.15                # K, cfd.fv.inlet_temperature
CP, RHO = 1007.0, 1.0595     # gas.heat_capacity, gas.density
FLOW = 1.4112 / 3600.0       # m3/s, inlet_1
CELL = 0.007                 # m, coupling cell
C_CORE, C_LIQ, C_POL = 1250.0, 4186.0, 1500.0  # J/(kg K): drying.heat_capacity, water, polymer


def latent(t):  # docs/models/drying.md, latent heat, J/kg
    c = t - 273.15
    return 2.50039e6 - 2368.3 * c + 0.431 * c * c - 0.01131 * c ** 3


def saturated_mass_fraction(t):  # Antoine (docs/models/drying.md, Antoine) at 1 atm, as a mass fraction
    p = 10 ** (10.19621 - 1730.63 / (t - 39.724))
    x = p / 101325.0
    return x * 18.015 / (x * 18.015 + (1 - x) * 28.9647)


tmp = h.tmpdir("drying-gas")
cfg = os.path.join(tmp, "drying-gas.yaml")
with open(cfg, "w") as f:
    f.write(CONFIG)
out = os.path.join(tmp, "run")
p = h.start_run(cfg, out)
log, _ = p.communicate(timeout=300)
print(log)
h.check(p.returncode == 0, "coupled drying run with the fv gas exited 0")

with open(os.path.join(out, "balances.csv")) as f:
    last = {k: float(v) for k, v in list(csv.DictReader(f))[-1].items()}
for k, v in last.items():
    print(f"  {k:34s} {v:.10g}")

# Balances. The exchange is exact by construction (film_drying.hpp, FvSolver::exchange,
# exchange.hpp), so what is left is round-off of sums over ~2e5 particle-steps and ~2e4
# cell-steps: 1e-9 relative, far inside the 0.1 %.
solvent = last["initial_liquid_kg"] + last["solvent_deposited_kg"]
sprayed_solvent = last["solvent_deposited_kg"]
h.check(sprayed_solvent > 1e-6, f"pellets received {sprayed_solvent:.3e} kg of solvent")
h.check(last["outlet_vapour_kg"] > 0 and last["gas_vapour_change_kg"] > 0,
        f"vapour in the gas {last['gas_vapour_change_kg']:.3e} kg, out of the outlet "
        f"{last['outlet_vapour_kg']:.3e} kg")
res = last["global_solvent_residual_kg"]
h.check(abs(res) < 1e-9 * solvent and abs(res) < 1e-3 * sprayed_solvent,
        f"solvent: initial + sprayed = pellets + gas + outlet, residual {res:.2e} kg "
        f"({res / sprayed_solvent:.1e} of the sprayed solvent)")
h.check(abs(last["vapour_released_kg"] - last["gas_exchange_vapour_kg"])
        < 1e-12 * last["vapour_released_kg"] + 1e-20,
        f"vapour the pellets gave {last['vapour_released_kg']:.9e} kg = the gas received "
        f"{last['gas_exchange_vapour_kg']:.9e} kg")
hr = last["vapour_reference_enthalpy_J_kg"]
pellet_side = last["heat_to_gas_J"] + last["vapour_enthalpy_released_J"] - hr * last["vapour_released_kg"]
h.check(abs(pellet_side - last["gas_exchange_heat_J"]) < 1e-9 * abs(hr * last["vapour_released_kg"]),
        f"heat the pellets gave (convective + sensible part of the vapour) {pellet_side:.9e} J "
        f"= the gas received {last['gas_exchange_heat_J']:.9e} J")
energy_scale = hr * sprayed_solvent  # latent-heat scale of what was sprayed
eres = last["global_energy_residual_J"]
h.check(abs(eres) < 1e-3 * energy_scale,
        f"energy: pellets + gas + outlet - (initial + spray + inlet) = {eres:.2e} J "
        f"({eres / energy_scale:.1e} of h_v x sprayed solvent, {energy_scale:.3f} J)")

import h5py  # Debian's python3-h5py
import numpy as np

with h5py.File(os.path.join(out, "gas.h5"), "r") as f:
    T = f["fields/temperature"][-1]        # [z, y, x]
    Y = f["fields/vapour_fraction"][-1]
    T_all = f["fields/temperature"][1:]
with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
    times = f["frames/time"][:]

    def frame(k):
        o, c = f["frames/offset"][k], f["frames/count"][k]
        return {n: f["particles/" + n][o:o + c]
                for n in ("temperature", "liquid_mass", "coating_mass", "diameter", "position")}
    a, b = frame(-3), frame(-1)
    tp_min = min(f["particles/temperature"][:].min(), 293.15)  # pellets, and the spray at 20 degC

# No overshoot: every gas cell of every frame stays above the coldest pellet, less the
# vapour's sensible enthalpy relative to h_v(T_r) (c_pv |T_p - T_r| dY / c_p < 0.05 K here).
h.check(T_all.min() > tp_min - 0.05 and T_all.max() <= T_IN + 1e-9,
        f"gas temperature within [{T_all.min():.3f}, {T_all.max():.3f}] K: never below the "
        f"coldest pellet ({tp_min:.3f} K), never above the inlet")

# In the spray zone (cone from the nozzle at the floor up to 45 mm: layers 0-5 on the axis)
# and above it, the gas is cooler and more humid than the inlet air (60 degC, dry).
axis = (slice(None), slice(1, 3), slice(1, 3))
zs = (np.arange(T.shape[0]) + 0.5) * CELL
for name, rows in (("in the spray zone (z < 45 mm)", zs < 0.045), ("above it", zs >= 0.045)):
    t_mean = T[axis][rows].mean()
    y_mean = Y[axis][rows].mean()
    h.check(T_IN - t_mean > 10.0 and y_mean > 5e-3,
            f"{name}: gas {t_mean - 273.15:.2f} degC (inlet 60), Y {y_mean:.5f} (inlet 0)")
    print(f"  T by layer (degC): {np.round(T[axis].mean(axis=(1, 2)) - 273.15, 2).tolist()}")

# Outlet energy budget (steady-flow energy equation of the gas between the inlet and the
# layer below the outlet): m c_p (T_in - T_out) = m Y_out L(T_p) + P_pellets, with P the
# pellets' enthalpy rise over the last 0.04 s from particles.h5 (heat capacities of core,
# water and polymer). The gas is not supersaturated at the outlet: Y_out <= Y_sat(T_out).
m = RHO * FLOW
t_out, y_out = T[-2].mean(), Y[-2].mean()
core = 1500.0 * math.pi * a["diameter"] ** 3 / 6


def enthalpy(fr):
    c = core * C_CORE + fr["liquid_mass"] * C_LIQ + fr["coating_mass"] * C_POL
    return float((c * (fr["temperature"] - 273.15)).sum())


p_pellets = (enthalpy(b) - enthalpy(a)) / (times[-1] - times[-3])
loss = m * CP * (T_IN - t_out)
budget = m * y_out * latent(float(b["temperature"].mean())) + p_pellets
print(f"  outlet: {t_out - 273.15:.3f} degC, Y {y_out:.5f} (saturation {saturated_mass_fraction(t_out):.5f}); "
      f"gas sensible loss {loss:.3f} W, latent heat carried + pellet heating {budget:.3f} W "
      f"(pellets {p_pellets:.3f} W)")
h.check(y_out <= saturated_mass_fraction(t_out), "outlet gas not supersaturated")
# 10 %: the gas content is still settling at 0.2 s (~2 flow-through times), the outlet is
# the cell-centre layer below the outlet face, and the spray brings 0.6 W at 20 degC.
h.check(abs(loss - budget) < 0.10 * loss,
        f"outlet cooling {loss:.2f} W = evaporation enthalpy budget {budget:.2f} W within 10 %")

# coating.csv (issue 6 item 7): one class here (a single diameter); count x mean coating
# mass is the coating on the pellets of balances.csv (same frame), and the spray reaches
# only the pellets in its cone, so the thickness varies (CV > 0).
with open(os.path.join(out, "coating.csv")) as f:
    crow = list(csv.DictReader(f))[-1]
total = float(crow["count"]) * float(crow["coating_mass_mean_kg"])
h.check(abs(total - last["coating_on_pellets_kg"]) < 1e-9 * total,
        f"coating.csv: {crow['count']} pellets x {float(crow['coating_mass_mean_kg']):.4e} kg = "
        f"balances.csv coating {last['coating_on_pellets_kg']:.4e} kg; thickness mean "
        f"{float(crow['thickness_mean_m']):.3e} m, CV {float(crow['thickness_cv']):.2f}")
h.check(float(crow["thickness_cv"]) > 0.0 and float(crow["growth_rate_m_s"]) > 0.0,
        "coating thickness varies between pellets and grows")
