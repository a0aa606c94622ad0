# expect: dem.neighbor.skin_model
# expect: per_particle
dem:
  neighbor: {skin_model: per_pellet}
