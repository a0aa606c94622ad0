# LAB CC coater: the shared base of configs/labcc/coating-*.yaml (docs/cases.md,
# Geometry, Pellets, LAB CC coating runs). Vessel geometry.vessel lab_cc (flat distributor D_c = 100 mm,
# tube D_t = 50 mm, H_t = 60 mm, partition gap H_p = 20 mm, cone 330 mm and expansion
# chamber 730 mm to 1.06 m, top open for the gas).
# Not in the source for the coating runs, so taken from the LAB CC drying runs of
# section 5 (run 2) and marked as assumptions, adjustable here: fluidization air 60 m3/h,
# atomization air 2.5 m3/h, spray 18 g/min; the air split of STREA-1 (58.2 % under the
# tube, r 8..25 mm; the rest through the annulus r 25..50 mm; atomization through the
# nozzle hole D_i = 16 mm); inlet air 50 degC (dry) for the ethanol-based coating.
# Coating liquid (section 4): ethyl cellulose / hydroxypropyl cellulose 50:50, 6 % w/w
# polymer in ethanol: drying.film with solvent ethanol, polymer_fraction 0.06.
# Pellets: MCC as configs/strea1/base.yaml (E reduced to 1e7 Pa, rho 1500 kg/m3), 180 g
# inserted by fill above the bed and poured in at the start.
run:
  name: labcc-coating
  end_time: 10.0
  coupling_dt: 1.0e-3
  output_interval: 0.01
  checkpoint_interval: 0.1
gas:
  density: 1.0924      # air, 50 degC (ideal gas at 1 atm)
  viscosity: 1.96e-5
geometry:
  vessel: lab_cc
  lab_cc: {closed_top: false}
grid:
  lower: [-0.125, -0.125, 0.0]
  upper: [0.125, 0.125, 1.06]
  cells: [32, 32, 136]
dem:
  substeps: 100
  insertion:
    model: fill
    seed: 2015
    fill:
      region: vessel
      vessel: {z_min: 0.04, z_max: 0.13}
      target: mass
      mass: 0.180
    size: {model: mixture}
  particle: {diameter: 1.77e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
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
    temperature: 323.15
    inlet_temperature: 323.15
    inlet_1: {flow_rate: 2.5, inner_radius: 0.0, outer_radius: 0.008}       # atomization
    inlet_2: {flow_rate: 34.92, inner_radius: 0.008, outer_radius: 0.025}   # 0.582 x 60
    inlet_3: {flow_rate: 25.08, inner_radius: 0.025, outer_radius: 0.050}   # 0.418 x 60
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
  film: {solvent: ethanol}
  spray: {rate: 18.0, polymer_fraction: 0.06}
