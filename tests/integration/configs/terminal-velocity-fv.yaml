# One 1.75 mm MCC pellet (1500 kg/m3) in air through the real processes with the fv gas
# solver (issue 5, coupled verification): settling in still air, or held in an upflow at
# its terminal velocity (Schiller-Naumann, docs/models/gas.md, terminal velocity: 7.95 m/s). The default is the
# still-air case: a 45 m column of one 0.1 m x 0.1 m cell per layer (cell/d = 57), closed at
# the bottom, outlet at the top; the pellet starts at rest at the top and falls ~35 m in
# 5 s. test_terminal_velocity_fv.py explains the grid (the self-induced gas velocity).
run:
  name: terminal-velocity-fv
  end_time: 5.0
  coupling_dt: 2.0e-3
  output_interval: 0.05
gas: {density: 1.2041, viscosity: 1.813e-5}
grid:
  lower: [-0.05, -0.05, -45.0]
  upper: [0.05, 0.05, 0.0]
  cells: [1, 1, 450]
dem:
  substeps: 100
  insertion:
    model: lattice
    lattice: {count: [1, 1, 1], origin: [0.0, 0.0, -0.25]}
  particle: {diameter: 1.75e-3, density: 1500.0}
  floor: {enabled: false}
cfd:
  backend: fv
coupling:
  drag: {model: schiller_naumann}
