# STREA-1 coater, air only (no particles), with the vessel from libs/geometry
# (geometry.vessel: strea1; docs/cases.md, Geometry and STREA-1 particle-motion runs, run 2 base case). Run:
#   build/bin/cfd-node --standalone cfd-node/examples/strea1-air-vessel.yaml --output runs/strea1-vessel
# Represented: the cone (D_c = 114 mm at H_0 = 20 mm up to the 250 mm chamber), the
# expansion chamber, and the Wurster tube (D_t = 50 mm, from the partition gap H_p = 15 mm
# to 165 mm) as blocked cells (centre outside Vessel::contains) and blocked faces (crossed
# by a wall, Surface::crosses). The distributor is taken FLAT (geometry.strea1.distributor:
# flat): the bowl's sloped ring would put the orifice annulus above the grid's bottom face,
# where the fv inlets cannot be placed yet. The outlet is the whole top of the grid box at
# the vessel top (0.40 m, closed_top: false).
#   inlet_1: the nozzle, atomization air 3.50 m3/h (the 5 mm orifice opens the four cells
#            around the axis, r < 6 mm).
#   inlet_2: central base D_i = 12 .. D_b = 52 mm, 58.2 % of the 73.3 m3/h fluidization air
#            (middle of the 52.9-63.5 % single-phase estimate, docs/cases.md, Geometry).
#   inlet_3: the orifice annulus D_b .. D_c = 114 mm, the remaining 41.8 %.
# No turbulence model (docs/models/gas.md); 7.8 mm cells (the tube is 6.4 cells across), so the
# split and pressure drop are coarse-grid estimates.
run:
  name: strea1-air-vessel
  end_time: 0.1
  coupling_dt: 1.0e-3
  output_interval: 0.05
gas:
  density: 1.2041      # air, 20 degC (docs/models/drying.md, air properties)
  viscosity: 1.813e-5
geometry:
  vessel: strea1
  strea1:
    distributor: flat
    closed_top: false
grid:
  lower: [-0.125, -0.125, 0.0]
  upper: [0.125, 0.125, 0.40]
  cells: [32, 32, 51]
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
    inlet_temperature: 293.15
    inlet_1: {flow_rate: 3.50, inner_radius: 0.0, outer_radius: 0.006}
    inlet_2: {flow_rate: 42.66, inner_radius: 0.006, outer_radius: 0.026}
    inlet_3: {flow_rate: 30.64, inner_radius: 0.026, outer_radius: 0.057}
