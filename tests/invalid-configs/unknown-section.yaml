# expect: unknown-section.yaml:3: fluid
# expect: valid top-level keys: run, gas, gravity, grid, dem, cfd, coupling, drying
fluid:
  density: 1.2
