# LAB CC drying runs (docs/cases.md, LAB CC drying runs): the shared base of
# configs/labcc/drying-N.yaml, with the values of run 2 (175 g of 1.8 mm pellets,
# fluidization 60 m3/h, atomization 2.5 m3/h, air 75 degC, 18 g/min of 6 % HPMC in water).
# Source: docs/cases.md, LAB CC drying runs, row "2" (the other rows change only what differs).
# Builds on base.yaml (the LAB CC coater: vessel lab_cc, grid, contact law, the STREA-1 air
# split 58.2 % under the tube, atomization air through the nozzle hole; see its comments).
# Assumptions, the same for all eight runs and adjustable here:
#  - inlet air dry ("dry fluidization and atomization air"); gas properties of dry air at
#    the inlet temperature and 1 atm (docs/models/drying.md, air properties: ideal gas, Sutherland, White);
#  - pellets start at 20 degC and dry; the solution arrives at 20 degC;
#  - the source sprays ~40 min then dries 2 min, far beyond a coupled simulation:
#    end_time (base.yaml, 10 s) is a short window, set run.end_time for longer;
#  - sorption isotherm of HPMC: the placeholder k = 11.6, N = 1 (the drying study in
#    docs/cases.md gives no isotherm data to fit).
extends: base.yaml
run:
  name: labcc-drying-2
  description: "LAB CC drying run 2: 175 g of 1.8 mm, 60 m3/h, 75 degC, 18 g/min 6 % HPMC"
gas: {density: 1.0139, viscosity: 2.0655e-05, conductivity: 0.02988}  # dry air, 75 degC, 1 atm
dem:
  insertion:
    fill: {mass: 0.175}
    size: {model: monodisperse}
  particle: {diameter: 1.8e-3}
cfd:
  fv:
    temperature: 348.15
    inlet_temperature: 348.15
    inlet_vapour_fraction: 0.0
    inlet_2: {flow_rate: 34.920, inner_radius: 0.008, outer_radius: 0.025}   # 0.582 x 60
    inlet_3: {flow_rate: 25.080, inner_radius: 0.025, outer_radius: 0.050}   # 0.418 x 60
drying:
  initial_temperature: 293.15
  film: {solvent: water, initial_liquid: 0.0, initial_coating: 0.0}
  spray: {rate: 18.0, polymer_fraction: 0.06, temperature: 293.15}
