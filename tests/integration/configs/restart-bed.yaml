# Kill-and-restart test case (tests/integration/test_restart.py): 500 pellets poured at
# random into a 20 mm square duct settle into a bed with lasting contacts (Hertz, tangential
# history, EPSD rolling springs: all per-contact state a checkpoint must carry), air flows
# up through it below minimum fluidization (fv gas with transported temperature and
# vapour), and a spray cone at the floor wets the lowest pellets, which the film model
# dries (drying-node). Checkpoints every 40 coupling steps; the run is a few seconds.
run:
  name: restart-bed
  end_time: 0.08
  coupling_dt: 2.0e-4
  output_interval: 0.002
  checkpoint_interval: 0.008
  checkpoint_keep: 2
gas: {density: 1.2041, viscosity: 1.813e-5}
grid:
  lower: [-0.01, -0.01, 0.0]
  upper: [0.01, 0.01, 0.06]
  cells: [4, 4, 12]
dem:
  substeps: 20
  threads: 1
  insertion:
    model: fill
    seed: 7
    fill:
      region: box
      box: {lower: [-0.01, -0.01, 0.0], upper: [0.01, 0.01, 0.04]}
      target: count
      count: 500
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  contact:
    rolling: epsd
    particle_particle: {rolling_friction: 0.1}
    particle_wall: {rolling_friction: 0.1}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-0.01, -0.01, 0.0], upper: [0.01, 0.01, 0.06]}
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 0.432, inner_radius: 0.0, outer_radius: 0.03}
    inlet_temperature: 333.15
coupling:
  drag: {model: gidaspow}
drying:
  enabled: true
  model: film
  film: {solvent: water}
  spray: {rate: 18.0, polymer_fraction: 0.06}   # the cone: geometry.spray_cone (defaults)
