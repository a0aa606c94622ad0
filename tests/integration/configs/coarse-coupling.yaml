# A fixed bed across a Wurster-like tube wall on a coupling grid coarser than the fluid grid
# (issue 5): fluid grid 12 x 12 x 30 cells of 3.5 mm (2 pellet diameters), coupling grid
# coarsened 3 x 3 x 3 (10.5 mm cells), a zero-thickness tube of radius 8 mm (z 10-80 mm)
# that cuts through coupling cells. 20 x 20 x 12 pellets of 1.75 mm on a 2 mm lattice
# (solid fraction 0.35) are held in place (1e9 kg/m3, no gravity) across the tube wall.
run:
  name: coarse-coupling
  end_time: 0.02
  coupling_dt: 2.0e-3
  output_interval: 0.01
gas: {density: 1.2041, viscosity: 1.813e-5}
gravity: [0.0, 0.0, 0.0]
grid:
  lower: [-0.021, -0.021, 0.0]
  upper: [0.021, 0.021, 0.105]
  cells: [12, 12, 30]
dem:
  substeps: 1
  insertion:
    model: lattice
    lattice:
      count: [20, 20, 12]
      origin: [-0.019, -0.019, 0.021]
      spacing: [2.0e-3, 2.0e-3, 2.0e-3]
  particle: {diameter: 1.75e-3, density: 1.0e9}
  floor: {enabled: false}
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 2.0}
    tube: {radius: 0.008, z0: 0.01, z1: 0.08}
coupling:
  drag: {model: gidaspow}
  coarsening: [3, 3, 3]
  interpolation: mapping
