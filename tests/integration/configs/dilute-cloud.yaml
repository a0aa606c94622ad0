# A dilute cloud of 512 pellets (1.75 mm, 1500 kg/m3, 3.5 mm apart: solids fraction 0.065,
# no contacts) released into an upflow that ramps from 0 to 3 m/s superficial over 0.05 s
# in a 28 mm square duct, through the real processes with fv (issue 5, coupling schemes).
# The drag is strong both ways (the cloud slows the gas it falls through) and the motion is
# smooth (no collisions), so runs that differ only in the coupling scheme differ by
# splitting error alone.
run:
  name: dilute-cloud
  end_time: 0.05
  coupling_dt: 1.0e-3
  output_interval: 0.01
gas: {density: 1.2041, viscosity: 1.813e-5}
grid:
  lower: [-0.014, -0.014, 0.0]
  upper: [0.014, 0.014, 0.14]
  cells: [4, 4, 20]
dem:
  substeps: 100
  insertion:
    model: lattice
    lattice:
      count: [8, 8, 8]
      origin: [-0.01225, -0.01225, 0.05225]
      spacing: [3.5e-3, 3.5e-3, 3.5e-3]
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0}
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 8.4672}
    ramp: {up_time: 0.05}
coupling:
  drag: {model: gidaspow}
