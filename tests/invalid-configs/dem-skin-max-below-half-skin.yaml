# expect: dem.neighbor.per_particle.max_half_skin
# expect: skin/2
dem:
  neighbor: {skin: 5.0e-4, skin_model: per_particle, per_particle: {max_half_skin: 1.0e-4}}
