# expect: dem.insertion.lattice: particles span x in [0.2, 0.2] m, outside the grid [-0.05, 0.05] m
dem:
  insertion:
    lattice: {origin: [0.2, 0.0, 0.1]}
