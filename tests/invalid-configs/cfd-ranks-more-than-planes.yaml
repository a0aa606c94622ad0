# Each gas rank owns at least one whole z-plane of the grid.
# expect: cfd.ranks: value 5 is more than the 4 z-planes of grid.cells
grid:
  cells: [10, 10, 4]
cfd:
  backend: fv
  ranks: 5
