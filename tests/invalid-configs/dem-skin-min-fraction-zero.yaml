# expect: dem.neighbor.per_particle.min_fraction
# expect: 0
dem:
  neighbor: {skin: 5.0e-4, skin_model: per_particle, per_particle: {min_fraction: 0.0}}
