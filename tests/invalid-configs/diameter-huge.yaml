# expect: diameter-huge.yaml:4: dem.particle.diameter: value 1e+308 is out of range: must be in (0, 0.1] m
# expect: (pellets and granules of a coater are 0.1-5 mm
dem:
  particle: {diameter: 1.0e308}
