# Quickstart (scripts/quickstart.sh): a small Wurster coater, all four processes coupled,
# with spray and drying, that circulates within a second and runs in a few minutes on 2
# cores. It ends with the analysis report (cycle-time and residence-time distributions per
# region, spray-zone statistics, coating growth) and a ParaView-ready run directory.
#
# Vessel: the STREA-1 of docs/cases.md, Geometry at half scale (every diameter and height
# halved: D_c 57 mm, D_e 125 mm, tube D_t 25 mm x H_t 75 mm, H_c 110 mm, H_0 10 mm), except
# the partition gap H_p = 15 mm (5 pellet diameters; at half scale, 7.5 mm is 2.5 diameters
# and the bed barely feeds the tube) and a flat distributor. Closed top (the outlet filter).
# Pellets: 60 g of 3 mm MCC-like pellets (2,830; 1500 kg/m3), larger than the 1.75 mm of the
# real runs so that few are needed, E lowered to 5e6 Pa for a DEM step of 3.3e-5 s (0.24 of
# the Rayleigh time). Terminal velocity in this air about 11 m/s; Wen-Yu U_mf 1.11 m/s.
# Air at 60 degC: 26 m3/h through the distributor under the tube (r < 12.5 mm; 15 m/s
# superficial there, above the pellets' terminal velocity), 14 m3/h through the annulus
# (1.9 m/s superficial, 1.7 U_mf: the annulus bed moves), 1 m3/h atomization air through
# the nozzle (r < 3 mm). These flows were chosen (not taken from a source) so that this
# half-scale coater circulates; the real runs' values are in configs/strea1 and labcc.
# Spray: 6 g/min of 6 % HPMC in water into a 25 mm cone (LAB CC drying runs, scaled).
# Coupling: Gidaspow drag, the parallel scheme (DEM and gas advance together; each gets
# half of the cores), 1 ms coupling step on a 8.3 mm grid (15 x 15 x 22 cells).
# Run longer: scripts/quickstart.sh --set run.end_time=10 (checkpoints every 0.5 s; a
# stopped run continues with `build/bin/wurster run configs/default.yaml --output
# runs/quickstart --restart`).
run:
  name: quickstart
  description: "Quickstart: half-scale STREA-1 coater, 60 g of 3 mm pellets, 26 + 14 + 1 m3/h of air at 60 degC, 6 g/min HPMC spray"
  end_time: 3.0
  coupling_dt: 1.0e-3
  output_interval: 0.01
  checkpoint_interval: 0.5
  scheme: parallel
gas: {density: 1.0595, viscosity: 1.999e-5, conductivity: 0.0288}   # air, 60 degC (docs/models/drying.md, air properties)
geometry:
  vessel: strea1
  strea1:
    distributor: flat
    closed_top: true
    d_e: 0.125
    d_t: 0.025
    d_c: 0.057
    d_i: 0.006
    d_n: 0.003
    h_e: 0.0633
    h_c: 0.110
    h_0: 0.010
    h_t: 0.075
    h_p: 0.015
  spray_cone: {height: 0.025}   # the spray zone: the drying node wets it, the analysis counts it
grid:
  lower: [-0.0625, -0.0625, 0.0]
  upper: [0.0625, 0.0625, 0.1833]
  cells: [15, 15, 22]
dem:
  substeps: 30
  neighbor: {skin: 1.0e-3}   # pellets reach ~5 m/s in the tube: a wide skin rebuilds less often
  insertion:
    model: fill
    seed: 2015
    fill:
      region: vessel
      vessel: {z_min: 0.03, z_max: 0.09}
      target: mass
      mass: 0.060
    size: {model: monodisperse}
  particle: {diameter: 3.0e-3, density: 1500.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3}
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: cdt
    particle_particle: {restitution: 0.85, friction: 0.38, rolling_friction: 0.45}
    particle_wall: {restitution: 0.6, friction: 0.6, rolling_friction: 0.45}
cfd:
  backend: fv
  fv:
    courant: 0.5
    convection: limited
    temperature: 333.15
    inlet_temperature: 333.15
    inlet_1: {flow_rate: 1.0, inner_radius: 0.0, outer_radius: 0.003}       # atomization
    inlet_2: {flow_rate: 26.0, inner_radius: 0.003, outer_radius: 0.0125}   # under the tube
    inlet_3: {flow_rate: 14.0, inner_radius: 0.0125, outer_radius: 0.0285}  # annulus
coupling:
  drag: {model: gidaspow}
  # The gas at a pellet from its mapping weights: the momentum the gas gives up is what the
  # pellets receive (trilinear weights reach across the tube wall and into the vessel's solid cells; docs/coupler.md,
  # "The gas at a pellet").
  interpolation: mapping
drying:
  enabled: true
  model: film
  initial_temperature: 293.15
  film: {solvent: water}
  spray: {rate: 6.0, polymer_fraction: 0.06}
