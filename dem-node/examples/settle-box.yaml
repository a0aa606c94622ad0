# Standalone DEM example: 4,000 MCC pellets (1.75 mm, docs/models/contact.md, material data set, E lowered to 1e7 Pa)
# released from a lattice into a 40 mm x 40 mm box and settled on the floor under gravity.
#   build/bin/dem-node --standalone dem-node/examples/settle-box.yaml --output runs/settle-box
# Time step: dt = 2e-3 / 200 = 1e-5 s, 0.17 of the Rayleigh time (5.87e-5 s) and ~9 steps per
# wall contact at 5 m/s (the check warns); impacts here stay below 1 m/s (free fall of
# 50 mm), where the wall contact lasts 1.3e-4 s = 13 steps.
run:
  name: settle-box
  end_time: 0.3
  coupling_dt: 2.0e-3
  output_interval: 0.02
grid:
  lower: [-0.03, -0.03, 0.0]
  upper: [0.03, 0.03, 0.1]
dem:
  substeps: 200
  threads: 0
  max_impact_speed: 1.0
  insertion:
    model: lattice
    lattice: {count: [20, 20, 10], origin: [-0.019, -0.019, 0.002], spacing: [0.002, 0.002, 0.002]}
    velocity: [0.0, 0.0, -0.5]
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-0.02, -0.02, 0.0], upper: [0.02, 0.02, 0.0]}
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: cdt
    particle_particle: {restitution: 0.85, friction: 0.38, rolling_friction: 0.45}
    particle_wall: {restitution: 0.6, friction: 0.6, rolling_friction: 0.45}
