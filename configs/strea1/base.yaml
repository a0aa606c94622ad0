# STREA-1 particle-motion runs: the shared base of configs/strea1/run-NN.yaml. On its own
# it is run 2, the base case (docs/cases.md, STREA-1 particle-motion runs): 200 g of 1749 um MCC pellets,
# partition gap H_p = 15 mm, Wurster tube H_t = 150 mm, fluidization air 73.3 m3/h,
# atomization air 3.50 m3/h, Gidaspow drag, ambient dry air (20 degC; no heating and no
# liquid in the PEPT runs, so drying is off). Each run-NN.yaml extends this file and
# overrides only what its row changes (gap, batch, tube, sizes, air flows).
#
# Vessel: geometry.vessel strea1 (libs/geometry, dimensions of docs/cases.md, Geometry)
# with its bowl distributor; the top is the outlet filter (a wall for the pellets, the
# outlet for the gas: from a settled bed, the start-up burst throws pellets 0.4 m high). The air enters through the
# distributor of the vessel (cfd.fv.distributor, as configs/strea1/air-only.yaml): the
# atomization air through the nozzle, 58.2 % of the fluidization air through the flat
# central base under the tube (D_i..D_b; the middle of the 52.9-63.5 % single-phase
# estimate of section 1) and the rest through the bowl's sloped orifice ring (D_b..D_c),
# with the wire-mesh screen over it as a porous layer. The atomization air is a sub-grid
# jet with its true momentum (cfd.fv.nozzle.model, docs/models/atomization-jet.md). For another split, change
# cfd.fv.distributor.central_fraction; the runs change the two flows.
# Pellets: inserted by fill (random, no overlaps, seeded) in the vessel above the bed
# region and poured into the bowl by gravity at the start of the run; material as the
# STREA-1 settle preset (docs/models/contact.md, material data, MCC: e 0.85 / 0.6, mu_s 0.38 / 0.6, mu_r
# 0.45, Hertz + Tsuji + history + CDT) with E reduced to 5e6 Pa, rho 1500 kg/m3
# (docs/cases.md, Pellets default). DEM step 1.41e-5 s = 1e-3 s / 71 substeps (0.17 of
# the Rayleigh time of a 1749 um pellet at 5e6 Pa). E = 5e6 rather than 1e7 or 2e7 (the
# same Rayleigh fraction each): over 0.4 s of run 2 the tube's solids flux and the solids
# in each region changed by at most 1.4 % and 2 % between the three, inside the flux's
# own block-to-block scatter, while 5e6 takes 29 % fewer DEM steps (docs/performance.md,
# "The DEM time step"). The ACCES MCC calibration scripts use 5e6-5e7 Pa.
# Run it: build/bin/wurster run configs/strea1/run-02.yaml (checkpoints every 0.1 s;
# continue a stopped run with --restart).
run:
  name: strea1-run-02
  description: "STREA-1 run 2 (base): gap 15 mm, 200 g of 1749 um, tube 150 mm, 73.3 / 3.50 m3/h"
  end_time: 10.0
  coupling_dt: 1.0e-3
  output_interval: 0.01
  checkpoint_interval: 0.1
gas:
  density: 1.2041      # air, 20 degC (docs/models/drying.md, air properties)
  viscosity: 1.813e-5
geometry:
  vessel: strea1
  strea1:
    distributor: bowl
    closed_top: true   # the outlet filter keeps the pellets in (the gas leaves through it)
    h_p: 0.015
    h_t: 0.150
grid:
  lower: [-0.125, -0.125, 0.0]
  upper: [0.125, 0.125, 0.40]
  cells: [32, 32, 51]
dem:
  substeps: 71   # 1e-3 s / 71 = 1.41e-5 s, 0.17 of the Rayleigh time at E = 5e6 Pa
  # Pellets reach several m/s in the tube and fountain: per-particle skins (half skin
  # |v_i| 50 dt, at least skin/2) keep the bed's lists short and rebuild less often for the
  # fast few; the same contacts and forces (docs/performance.md, "Per-particle skins in
  # the base case": 757 -> 707 s per simulated second, list builds 139 -> 66). The skin
  # speed is also the pellet's speed relative to its partners (a slow pellet beside a
  # fast one is what reached its skin first), so the slow bed can have half the skin:
  # 21 % fewer listed pairs and 9 builds against 12, 10 % fewer DEM instructions per
  # particle-step (docs/performance.md, "The DEM per particle-step in the coater").
  neighbor:
    skin: 5.0e-4
    skin_model: per_particle
    per_particle: {speed: relative, min_fraction: 0.5}
  insertion:
    model: fill
    seed: 2015
    fill:
      region: vessel
      vessel: {z_min: 0.045, z_max: 0.110}
      target: mass
      mass: 0.200
    size: {model: monodisperse}
  particle: {diameter: 1.749e-3, density: 1500.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3}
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
    # The gas solver's idle thread polls 5e-5 s for the next loop before it sleeps: on a quiet
    # 2-core machine the base case's gas step then takes 0.12-0.17 s against 0.20-0.35 s
    # sleeping at once (docs/performance.md, the gas solver on 2 threads). On a shared,
    # loaded machine set 0. Timing only: results are bitwise the same.
    thread_poll: 5.0e-5
    courant: 0.5
    convection: limited
    transport_scalars: false   # ambient air, no heating, no liquid
    distributor:
      enabled: true
      fluidization_flow: 73.3
      central_fraction: 0.582
      atomization_flow: 3.50
      open_area_fraction: 0.04
    # The atomization air as a sub-grid round jet: true mass and momentum flux (U_J = 49.5
    # m/s through D_n = 5 mm) and the jet's eddy viscosity (docs/models/atomization-jet.md);
    # 'inlet' gives it the nozzle faces' 4 m/s, a twelfth of its momentum.
    nozzle: {model: subgrid_jet}
    screen:
      enabled: true
      open_area_fraction: 0.36
      aperture: 2.5e-4
coupling:
  drag: {model: gidaspow}
  # The gas at a pellet from the pellet's own mapping weights, not trilinearly between cell
  # centres: the trilinear stencil reaches across the tube wall and into the vessel's solid
  # cells, and in this vessel the pellets got 4.7-6.1 % less drag than the gas gave up in
  # every frame of a 0.3 s window; with the mapping's weights the two are equal to
  # round-off (docs/coupler.md, "The gas at a pellet").
  interpolation: mapping
drying:
  enabled: false
