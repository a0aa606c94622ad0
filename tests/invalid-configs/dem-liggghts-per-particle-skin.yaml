# LIGGGHTS has one neighbour skin for all particles (docs/dem-backends.md).
# expect: dem.neighbor.skin_model
# expect: 'per_particle' with dem.backend = liggghts
# expect: uniform
dem:
  backend: liggghts
  neighbor: {skin_model: per_particle}
