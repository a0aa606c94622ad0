# STREA-1 coater, air only (no particles), as far as the fv backend's minimal blocking goes
# (docs/cases.md, Geometry and STREA-1 particle-motion runs, run 2 base case). Run standalone:
#   build/bin/cfd-node --standalone cfd-node/examples/strea1-air.yaml --output runs/strea1-air
# Represented: the vessel as a cylinder of the distributor diameter D_c = 114 mm (the cone
# and the expansion chamber are not: cells outside r = 57 mm are solid), the Wurster tube
# (D_t = 50 mm, zero-thickness wall) from the partition gap H_p = 15 mm to H_p + H_t = 165 mm,
# a flat distributor at z = 0 with three inlets, and a fixed-pressure outlet at the top.
#   inlet_1: the nozzle, atomization air 3.50 m3/h; the 5 mm orifice is smaller than a 5 mm
#            cell, so it opens the four cells around the axis (r < 6 mm, 1e-4 m2).
#   inlet_2: central base of the bowl (D_i = 12 .. D_b = 52 mm), 58.2 % of the 73.3 m3/h
#            fluidization air (middle of the 52.9-63.5 % single-phase estimate).
#   inlet_3: the orifice annulus outside D_b, the remaining 41.8 %.
# The flow at these Reynolds numbers (~2e4 in the tube) is turbulent; there is no turbulence
# model here (docs/models/gas.md), and the TVD convection supplies the only dissipation.
run:
  name: strea1-air
  end_time: 0.1
  coupling_dt: 1.0e-3
  output_interval: 0.01
gas:
  density: 1.2041      # air, 20 degC (docs/models/drying.md, air properties)
  viscosity: 1.813e-5
grid:
  lower: [-0.06, -0.06, 0.0]
  upper: [0.06, 0.06, 0.3]
  cells: [24, 24, 60]
dem:
  insertion:
    model: lattice
    lattice: {count: [1, 1, 1], origin: [0.0, 0.0, 0.2], spacing: [0.005, 0.005, 0.005]}
cfd:
  backend: fv
  fv:
    courant: 0.5
    convection: limited
    temperature: 293.15
    vessel_radius: 0.057
    tube: {radius: 0.025, z0: 0.015, z1: 0.165}
    inlet_1: {flow_rate: 3.50, inner_radius: 0.0, outer_radius: 0.006}
    inlet_2: {flow_rate: 42.66, inner_radius: 0.006, outer_radius: 0.026}
    inlet_3: {flow_rate: 30.64, inner_radius: 0.026, outer_radius: 0.057}
