# One 1.75 mm MCC pellet released in still air: it must reach the terminal velocity of
# docs/models/gas.md, terminal velocity (7.95 m/s at 20 degC, 1500 kg/m3, Schiller-Naumann drag).
run:
  name: terminal-velocity
  end_time: 4.0
  coupling_dt: 2.0e-3
  output_interval: 0.05
gas:
  density: 1.2041
  viscosity: 1.813e-5
grid:
  lower: [-0.05, -0.05, -80.0]
  upper: [0.05, 0.05, 1.0]
  cells: [1, 1, 1]
dem:
  substeps: 100
  insertion:
    model: lattice
    lattice: {count: [1, 1, 1], origin: [0.0, 0.0, 0.5]}
  particle: {diameter: 1.75e-3, density: 1500.0}
  floor: {enabled: false}
cfd:
  backend: prescribed
  prescribed: {profile: uniform, velocity: [0.0, 0.0, 0.0]}
coupling:
  drag: {model: schiller_naumann}
