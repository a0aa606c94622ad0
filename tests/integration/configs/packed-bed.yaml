# A packed bed in a square duct, through the real processes with the fv gas solver
# (issue 5, coupled verification). 16 x 16 x 40 pellets of 1.75 mm on a simple cubic lattice
# touching each other fill coupling cells of 4 x 4 x 4 pellets exactly, so the PCM gas
# fraction is uniform, 1 - pi/6 = 0.4764, in the bed (z 0.07-0.14 m). The pellets are held
# in place by making them very heavy (1e9 kg/m3, no gravity): over the 0.1 s of the run the
# drag moves them by ~1e-7 m. The gas enters through the whole bottom face.
run:
  name: packed-bed
  end_time: 0.1
  coupling_dt: 2.0e-3
  output_interval: 0.02
gas: {density: 1.2041, viscosity: 1.813e-5}
gravity: [0.0, 0.0, 0.0]
grid:
  lower: [-0.014, -0.014, 0.0]
  upper: [0.014, 0.014, 0.21]
  cells: [4, 4, 30]
dem:
  substeps: 1
  insertion:
    model: lattice
    lattice:
      count: [16, 16, 40]
      origin: [-0.013125, -0.013125, 0.070875]
      spacing: [1.75e-3, 1.75e-3, 1.75e-3]
  particle: {diameter: 1.75e-3, density: 1.0e9}
  floor: {enabled: false}
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 0.84672, inner_radius: 0.0, outer_radius: 0.03}
coupling:
  drag: {model: gidaspow}
