# STREA-1 coater, air only (no particles): the single-phase flow study of
# docs/cases.md, Geometry and STREA-1 particle-motion runs (run 2, base case). Run:
#   build/bin/cfd-node --standalone configs/strea1/air-only.yaml --output runs/strea1-air-only
# and read the last lines: the fluidization air up the Wurster tube vs the annulus at
# mid-tube height, and the pressure drop.
#
# Vessel (geometry.vessel: strea1, libs/geometry): bowl distributor (flat central base
# D_b = 52 mm at z = 0 with the nozzle hole D_i = 12 mm, sloped ring up to D_c = 114 mm at
# H_d = 17 mm), connection to H_0 = 20 mm, cone to the 250 mm chamber, top at 0.40 m open
# (outlet, fixed pressure). Tube D_t = 50 mm, H_t = 150 mm, partition gap H_p = 15 mm.
# In the fv grid: cells whose centre lies outside the vessel are solid, faces crossed by
# the tube wall are blocked (cfd-node/README.md).
#
# Inlets (cfd.fv.distributor): 73.3 m3/h fluidization air, 58.2 % through the open
# central base (middle of the 52.9-63.5 % single-phase estimate, docs/cases.md, Geometry),
# 41.8 % through the orifice ring; 3.50 m3/h atomization air through the nozzle (5 mm
# orifice; on 7.8 mm cells the four faces around the axis). The sloped ring enters through
# the upward faces of the blocked-cell staircase under the bowl surface (their horizontal
# area); the orifices (~4 % open) are not resolved: uniform superficial velocity, and the
# perforated-plate loss is reported separately. Screen (cfd.fv.screen): the wire mesh
# (porosity 0.36, aperture 0.25 mm) as a porous zone in the first cell layer above the
# distributor (docs/models/distributor.md, wire-mesh screen, Blevins K(Re)).
# No turbulence model (docs/models/gas.md). 7.8 mm cells: the tube is 6.4 cells across, the
# bowl's slope 2-3 cells high; the split and the pressure drop are coarse-grid figures.
run:
  name: strea1-air-only
  end_time: 0.6
  coupling_dt: 1.0e-3
  output_interval: 0.1
gas:
  density: 1.2041      # air, 20 degC (docs/models/drying.md, air properties)
  viscosity: 1.813e-5
geometry:
  vessel: strea1
  strea1:
    distributor: bowl
    closed_top: false
grid:
  lower: [-0.125, -0.125, 0.0]
  upper: [0.125, 0.125, 0.40]
  cells: [32, 32, 51]
dem:
  # One pellet (the config needs one); 100 substeps give it a DEM step that passes the
  # time-step check (docs/config.md), so `wurster check` and `wurster run` accept the preset
  # too. cfd-node --standalone ignores the DEM keys.
  substeps: 100
  insertion:
    model: lattice
    lattice: {count: [1, 1, 1], origin: [0.0, 0.0, 0.2], spacing: [0.005, 0.005, 0.005]}
cfd:
  backend: fv
  fv:
    courant: 0.5
    convection: limited
    transport_scalars: false   # air only, isothermal
    distributor:
      enabled: true
      fluidization_flow: 73.3
      central_fraction: 0.582
      atomization_flow: 3.50
      open_area_fraction: 0.04
    # The atomization air as a sub-grid round jet: true mass and momentum flux (U_J = 49.5
    # m/s through D_n = 5 mm) and the jet's eddy viscosity (docs/models/atomization-jet.md);
    # 'inlet' gives it the nozzle faces' 4 m/s, a twelfth of its momentum.
    nozzle: {model: subgrid_jet}
    screen:
      enabled: true
      open_area_fraction: 0.36
      aperture: 2.5e-4
