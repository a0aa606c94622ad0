# A poured monodisperse bed (issue 3, verification: settles to a solids fraction of
# 0.58-0.64): 3,500 spheres of 2 mm dropped at random (no overlaps, seeded) from up to 80 mm
# into a 32 mm square box, settled under gravity with the material of the issue's benchmark
# (1500 kg/m3, E = 5e6 Pa, nu = 0.3, e = 0.6, mu = 0.3, Hertz + Tsuji + history, no rolling
# resistance, the same for the walls). dem-node --standalone; test_poured_packing.py
# measures the solids fraction in the interior, 3 diameters from every wall and the surface.
run:
  name: poured-bed
  end_time: 0.5
  coupling_dt: 1.0e-3
  output_interval: 0.05
grid:
  lower: [-0.016, -0.016, 0.0]
  upper: [0.016, 0.016, 0.1]
dem:
  substeps: 50            # dt = 2e-5 s, 0.21 of the Rayleigh time of a 2 mm pellet
  max_impact_speed: 1.5   # dropped from 80 mm: 1.25 m/s
  neighbor: {skin: 5.0e-4}
  write_state: false
  insertion:
    model: fill
    seed: 7
    fill:
      region: box
      box: {lower: [-0.016, -0.016, 0.0], upper: [0.016, 0.016, 0.08]}
      target: count
      count: 3500
    size: {model: monodisperse}
  particle: {diameter: 2.0e-3, density: 1500.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-0.016, -0.016, 0.0], upper: [0.016, 0.016, 0.1]}
  wall: {model: elastic}
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: none
    particle_particle: {restitution: 0.6, friction: 0.3}
    particle_wall: {restitution: 0.6, friction: 0.3}
