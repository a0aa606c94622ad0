# Standalone DEM preset: the initial bed of the STREA-1 base case (docs/cases.md,
# Geometry, Pellets and STREA-1 particle-motion runs, run 2): 200 g of 1.75 mm MCC pellets (about 47,600 at 1500 kg/m3) inserted at random
# without overlaps in the vessel above the bed region, poured and settled under gravity into
# the bowl around the 150 mm Wurster tube at a 15 mm partition gap.
#   build/bin/dem-node --standalone dem-node/examples/strea1-settle.yaml --output runs/strea1-settle
# The last frame of runs/strea1-settle/particles.h5 is the settled bed for coupled runs:
#   dem: {insertion: {model: bed_file, bed_file: {path: runs/strea1-settle/particles.h5}}}
# Material: the MCC set of docs/models/contact.md, material data (ACCES granudrum: e_pp 0.85, e_pw 0.6,
# mu_s 0.38 / 0.6, mu_r 0.45, nu 0.3; Hertz + history + CDT) with E reduced to 5e6 Pa (as the
# coupled runs, configs/strea1/base.yaml) and rho = 1500 kg/m3 (docs/cases.md, Pellets default).
# Time step: dt = 2e-3 / 141 = 1.42e-5 s, 0.17 of the Rayleigh time (8.30e-5 s). Free fall
# from at most 110 mm gives impacts below 1.5 m/s, where a wall contact lasts about 1.6e-4 s =
# 11 steps (the check warns, as for settle-box); the contacts of the dense bed are far slower.
# Overlap check (docs/models/contact.md, material data): Hertz, a 1.75 mm pellet under the weight of a ~40 mm column
# at solids fraction 0.6 has a mean overlap of about 0.16 % of d (0.1 % at 1e7 Pa; overlap ~ E^-2/3).
run:
  name: strea1-settle
  end_time: 0.6
  coupling_dt: 2.0e-3
  output_interval: 0.02
grid:
  lower: [-0.125, -0.125, 0.0]
  upper: [0.125, 0.125, 0.4]
geometry:
  vessel: strea1
  strea1: {h_t: 0.150, h_p: 0.015}
dem:
  substeps: 141
  threads: 1
  max_impact_speed: 1.5
  insertion:
    model: fill
    seed: 2015
    fill:
      region: vessel
      vessel: {z_min: 0.045, z_max: 0.110}
      target: mass
      mass: 0.200
    size: {model: monodisperse}
    velocity: [0.0, 0.0, 0.0]
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3}
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: cdt
    particle_particle: {restitution: 0.85, friction: 0.38, rolling_friction: 0.45}
    particle_wall: {restitution: 0.6, friction: 0.6, rolling_friction: 0.45}
