# expect: grid.cells / dem.insertion.lattice.count: 1e+12 cells and 1 particles need about 1e+06 GB
# expect: more than the
# 1e12 cells: about 1 kB each, 1 PB, more than any machine has.
grid:
  cells: [10000, 10000, 10000]
