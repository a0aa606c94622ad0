# Performance case of issue 5: a bubbling bed of 47,652 pellets (1.75 mm, 1500 kg/m3, about
# 200 g; a 38 x 38 x 33 lattice with a 1.75 mm gap to the walls) in a 70 mm square duct,
# air at 1.2 m/s superficial (1.7 U_mf of Wen-Yu), through the real processes with fv.
# The coupler writes the breakdown of a coupling step's wall time (DEM, CFD, mapping, drag,
# transport) to logs/coupler.log; timings.csv has the parts. bench/run-coupled-verification.sh
# runs it. The pellets start on a cubic lattice, so the first ~0.1 s is the bed lifting and
# breaking up; the costs per step are those of the dense bed throughout.
run:
  name: bubbling-48k
  end_time: 0.03
  coupling_dt: 1.0e-4
  output_interval: 0.01
gas: {density: 1.2041, viscosity: 1.813e-5}
grid:
  lower: [-0.035, -0.035, 0.0]
  upper: [0.035, 0.035, 0.28]
  cells: [10, 10, 40]
dem:
  substeps: 10
  insertion:
    model: lattice
    lattice:
      count: [38, 38, 33]
      origin: [-0.032375, -0.032375, 0.000875]
      spacing: [1.75e-3, 1.75e-3, 1.75e-3]
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-0.035, -0.035, 0.0], upper: [0.035, 0.035, 0.28]}
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 21.168}
coupling:
  drag: {model: gidaspow}
