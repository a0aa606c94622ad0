# STREA-1 initial bed, step 1 of 2: pour and settle 200 g of 1.75 mm pellets (run 2 of
# docs/cases.md, STREA-1 particle-motion runs: 150 mm Wurster tube at a 15 mm partition gap).
#   build/bin/dem-node --standalone configs/strea1/settle-200g.yaml --output runs/strea1-settle-200g
# then step 2 (configs/strea1/settle-200g-final.yaml) relaxes the bed with the real pellet
# coefficients and writes the bed for coupled runs (its dem_state.h5).
#
# 200 g / (1500 kg/m3 x pi/6 (1.75 mm)^3) = 47,515 pellets, inserted at random without
# overlaps in the vessel between z = 45 and 110 mm (inside and outside the tube), at rest.
# Material: the MCC set of docs/models/contact.md, material data (Hertz + history; mu_s 0.38 pp / 0.6 pw,
# mu_r 0.45, nu 0.3) with E reduced to 1e7 Pa, rho 1500 kg/m3, and rolling resistance by
# EPSD (Ai et al. 2011) instead of the set's CDT: both limit the rolling torque to
# mu_r R* F_n, but CDT's constant torque flips sign every step on a pellet at rest and makes
# a resting bed jitter (docs/models/contact.md, rolling resistance); EPSD's spring does not.
# SETTLING TRICKS (not the physics of the final bed; step 2 runs the real coefficients on
# the resting bed):
# - restitution 0.3 pellet-pellet and pellet-wall instead of 0.85 / 0.6, so the pour stops
#   bouncing sooner. Restitution sets only how much energy a collision loses (a poured
#   bed's solids fraction depends weakly on it).
# - pellet-wall sliding friction 0.1 instead of 0.6. Pellets inserted next to the steep cone
#   wall (17 deg from vertical) slide down it in a monolayer that jams as a ring (the
#   circumference shrinks downward) and clings there: with 0.6, the first settle kept
#   ~1,800 pellets stuck on the cone wall 8-25 mm above the bed surface after 0.6 s, creeping
#   down by ~20 per 0.1 s. A real bed is loaded by pouring onto the bed, not by spawning
#   pellets at the wall; with 0.1 they slide onto the bed surface.
# Time step: coupling_dt / substeps = 1.42e-5 s, 0.17 of the Rayleigh time (8.30e-5 s at
# E = 5e6 Pa, the modulus of the coupled runs, configs/strea1/base.yaml); a free fall from at
# most 110 mm gives impacts below 1.5 m/s, a wall contact of ~1.6e-4 s = 11 steps (the check
# warns); the contacts of the dense bed are far slower.
# dem.neighbor.sort_interval: the pellets are inserted in random order; reordering them by
# cell every 20 neighbour-list builds keeps neighbours close in memory (speed only).
run:
  name: strea1-settle-200g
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
  substeps: 141   # 2e-3 s / 141 = 1.42e-5 s
  threads: 0
  max_impact_speed: 1.5
  neighbor: {skin: 2.5e-4, sort_interval: 20}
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
    rolling: epsd
    particle_particle: {restitution: 0.3, friction: 0.38, rolling_friction: 0.45}
    particle_wall: {restitution: 0.3, friction: 0.1, rolling_friction: 0.45}
