# LAB CC drying run 7: wurster-cases.md section 5, row "7": 175 g of
# 1.8 mm pellets, fluidization 60 m3/h, atomization 2.5 m3/h, air 75 degC, spray
# 10 g/min of 6 % HPMC in water.
# Complete file (configs/ had no include/extends mechanism on main when it was written);
# every drying-N.yaml is this file with the row's values changed, so diff two of them to
# see what a run varies. Shared choices, the same in all eight and marked as assumptions:
#  - vessel geometry.vessel lab_cc (section 1: flat distributor D_c = 100 mm, tube 50 mm x
#    60 mm, partition gap 20 mm), top open; grid and contact law as configs/labcc (e2e);
#  - air split of STREA-1 (section 1: 58.2 % of the fluidization air under the tube,
#    r 8-25 mm, the rest through the annulus r 25-50 mm); atomization air through the
#    nozzle hole D_i = 16 mm; inlet air dry ("dry fluidization and atomization air");
#  - gas properties of dry air at 75 degC and 1 atm (physics.md 4.6: ideal gas,
#    Sutherland, White's conductivity);
#  - pellets start at 20 degC and dry; the solution arrives at 20 degC; the source runs
#    spray for ~40 min then dry for 2 min, far beyond a coupled simulation, so end_time is
#    a short window (set run.end_time for longer);
#  - sorption isotherm of HPMC: the placeholder k = 11.6, N = 1 (physics.md and
#    wurster-cases.md give no isotherm data to fit).
run:
  name: labcc-drying-7
  end_time: 10.0
  coupling_dt: 1.0e-3
  output_interval: 0.01
gas:
  density: 1.0139      # dry air, 75 degC, 1 atm
  viscosity: 2.0655e-05
  conductivity: 0.02988
  heat_capacity: 1007.0
geometry:
  vessel: lab_cc
  lab_cc: {closed_top: false}
grid:
  lower: [-0.125, -0.125, 0.0]
  upper: [0.125, 0.125, 1.06]
  cells: [32, 32, 136]
dem:
  substeps: 100
  insertion:
    model: fill
    seed: 2015
    fill:
      region: vessel
      vessel: {z_min: 0.04, z_max: 0.13}
      target: mass
      mass: 0.175
  particle: {diameter: 1.8e-03, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: cdt
    particle_particle: {restitution: 0.85, friction: 0.38, rolling_friction: 0.45}
    particle_wall: {restitution: 0.6, friction: 0.6, rolling_friction: 0.45}
cfd:
  backend: fv
  fv:
    temperature: 348.15
    inlet_temperature: 348.15
    inlet_vapour_fraction: 0.0
    inlet_1: {flow_rate: 2.5, inner_radius: 0.0, outer_radius: 0.008}       # atomization
    inlet_2: {flow_rate: 34.920, inner_radius: 0.008, outer_radius: 0.025}   # 0.582 x 60
    inlet_3: {flow_rate: 25.080, inner_radius: 0.025, outer_radius: 0.050}   # 0.418 x 60
coupling:
  drag: {model: gidaspow}
drying:
  enabled: true
  model: film
  initial_temperature: 293.15
  film: {solvent: water, initial_liquid: 0.0, initial_coating: 0.0}
  spray: {rate: 10.0, polymer_fraction: 0.06, temperature: 293.15, cone_height: 0.045, cone_half_angle: 30.0}
