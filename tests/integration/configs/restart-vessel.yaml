# Kill-and-restart test case in a coater (tests/integration/test_restart.py vessel): 400
# pellets of a 1749 / 2665 um mixture dropped into the STREA-1 bowl around the Wurster tube
# (geometry.vessel strea1: wall contacts on the revolved profile's segments and the tube,
# each with its own spring), Hertz + history + CDT, air through the distributor on a
# coarse fv grid blocked by the vessel. Checkpoints every 20 coupling steps.
run:
  name: restart-vessel
  end_time: 0.16
  coupling_dt: 1.0e-3
  output_interval: 0.004
  checkpoint_interval: 0.02
gas: {density: 1.2041, viscosity: 1.813e-5}
geometry:
  vessel: strea1
  strea1: {distributor: flat, closed_top: false}
grid:
  lower: [-0.125, -0.125, 0.0]
  upper: [0.125, 0.125, 0.40]
  cells: [8, 8, 13]
dem:
  substeps: 100
  threads: 1
  insertion:
    model: fill
    seed: 11
    fill:
      region: vessel
      vessel: {z_min: 0.02, z_max: 0.06}
      target: count
      count: 400
    size:
      model: mixture
      mixture: {diameters: "1.749e-3, 2.665e-3", mass_fractions: "0.5, 0.5"}
  particle: {diameter: 1.749e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  contact:
    rolling: cdt
    particle_particle: {rolling_friction: 0.45}
    particle_wall: {rolling_friction: 0.45}
cfd:
  backend: fv
  fv:
    transport_scalars: false
    inlet_1: {flow_rate: 20.0, inner_radius: 0.0, outer_radius: 0.06}  # 31 mm cells: the 12 faces under the plate
coupling:
  drag: {model: gidaspow}
