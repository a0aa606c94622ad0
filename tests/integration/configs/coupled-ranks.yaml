# The coupled DEM over ranks against one process (test_coupled_ranks.py,
# docs/parallel-dem.md, coupled): 600 spheres of 1.5 and 2 mm (half and half by mass) filled
# at random into a 30 mm square duct up to 60 mm and thrown down and sideways (1 m/s down,
# 0.3 m/s along x) into air that flows up at 0.5 m/s superficial (fv gas, two-way coupled):
# within the 20 ms they land, pile up and slide across the slab boundaries while the drag
# and the gas fraction change every coupling step. Tangential and rolling springs.
run:
  name: coupled-ranks
  end_time: 0.02
  coupling_dt: 5.0e-4
  output_interval: 0.002
gas: {density: 1.2041, viscosity: 1.813e-5}
grid:
  lower: [-0.015, -0.015, 0.0]
  upper: [0.015, 0.015, 0.1]
  cells: [6, 6, 20]
dem:
  substeps: 50            # dt = 1e-5 s, 0.14 of the Rayleigh time of a 1.5 mm pellet
  max_impact_speed: 1.5   # 1 m/s thrown, up to 60 mm of fall: 1.45 m/s
  threads: 1
  insertion:
    model: fill
    seed: 11
    velocity: [0.3, 0.0, -1.0]
    fill:
      region: box
      box: {lower: [-0.015, -0.015, 0.0], upper: [0.015, 0.015, 0.06]}
      target: count
      count: 600
    size:
      model: mixture
      mixture: {diameters: "1.5e-3, 2.0e-3", mass_fractions: "0.5, 0.5"}
  particle: {diameter: 2.0e-3, density: 1500.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-0.015, -0.015, 0.0], upper: [0.015, 0.015, 0.1]}
  wall: {model: elastic}
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: epsd
    particle_particle: {restitution: 0.6, friction: 0.3, rolling_friction: 0.1}
    particle_wall: {restitution: 0.6, friction: 0.3, rolling_friction: 0.1}
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 1.62, inner_radius: 0.0, outer_radius: 0.03}
coupling:
  drag: {model: gidaspow}
