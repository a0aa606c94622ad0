# The decomposed DEM against one process (test_dem_ranks.py, docs/parallel-dem.md): 3,000
# spheres of 1.5 and 2 mm (by mass half and half) filled at random into a 30 mm square box
# up to 60 mm and thrown down and sideways (1 m/s down, 0.3 m/s along x), so that within
# the 20 ms horizon they land, pile up, hit the side walls and slide and roll on each other
# across the slab boundaries (tall column: slabs along z that move as the bed compacts).
# History everywhere: the tangential spring (history) and the rolling spring (epsd).
run:
  name: dem-ranks
  end_time: 0.02
  coupling_dt: 1.0e-3
  output_interval: 0.01
grid:
  lower: [-0.015, -0.015, 0.0]
  upper: [0.015, 0.015, 0.1]
dem:
  substeps: 100           # dt = 1e-5 s, 0.14 of the Rayleigh time of a 1.5 mm pellet
  max_impact_speed: 1.5   # 1 m/s thrown, up to 60 mm of fall: 1.45 m/s
  threads: 1
  write_state: false
  insertion:
    model: fill
    seed: 11
    velocity: [0.3, 0.0, -1.0]
    fill:
      region: box
      box: {lower: [-0.015, -0.015, 0.0], upper: [0.015, 0.015, 0.06]}
      target: count
      count: 3000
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
