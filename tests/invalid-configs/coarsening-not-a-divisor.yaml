# expect: coupling.coarsening: 3 in x does not divide grid.cells 10 (allowed: a divisor of each grid.cells entry)
grid:
  cells: [10, 10, 40]
coupling:
  coarsening: [3, 2, 4]
