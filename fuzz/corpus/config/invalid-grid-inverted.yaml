# expect: grid.upper: z = 0 must exceed grid.lower z = 0.5
grid:
  lower: [-0.05, -0.05, 0.5]
  upper: [0.05, 0.05, 0.0]
