# A bed of 5,120 pellets (1.75 mm, 1500 kg/m3, about 21.6 g) in a 28 mm square duct,
# fluidized with air at 1.2 m/s superficial (U_mf of Wen-Yu: 0.69 m/s, docs/models/gas.md, terminal velocity),
# through the real processes with the fv gas solver (issue 5, coupled verification).
# Once fluidized the pressure drop across the bed must equal its buoyant weight over the
# cross-section (docs/models/gas.md, bed weight): M g (1 - rho/rho_p) / A = 269.5 Pa.
run:
  name: fluidized-bed
  end_time: 0.3
  coupling_dt: 1.0e-4
  output_interval: 0.005
gas: {density: 1.2041, viscosity: 1.813e-5}
grid:
  lower: [-0.014, -0.014, 0.0]
  upper: [0.014, 0.014, 0.21]
  cells: [4, 4, 30]
dem:
  substeps: 10
  insertion:
    model: lattice
    lattice:
      count: [16, 16, 20]
      origin: [-0.013125, -0.013125, 0.000875]
      spacing: [1.75e-3, 1.75e-3, 1.75e-3]
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-0.014, -0.014, 0.0], upper: [0.014, 0.014, 0.21]}
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 3.38688, inner_radius: 0.0, outer_radius: 0.03}
coupling:
  drag: {model: gidaspow}
