# The LIGGGHTS backend maps only our Hertz-Mindlin law (docs/dem-backends.md).
# expect: dem.contact.normal
# expect: 'linear' with dem.backend = liggghts
# expect: hertz
dem:
  backend: liggghts
  contact: {normal: linear, damping: linear_viscous}
