# Test case (the quickstart of the first sessions): 216 MCC pellets (1.75 mm) released in a 50 mm tube of hot air (60 degC) with a
# laminar pipe profile (mean 5 m/s, centre 10 m/s). Near the axis the gas is faster than the
# pellets' terminal velocity (7.95 m/s) and carries them up; near the wall they fall to the
# floor. A nozzle at the centre of the floor sprays 18 g/min of 6 % HPMC in water into a
# 45 mm cone (LAB CC drying runs); the drying-node wets, heats and dries each pellet from
# the air it sees, and the polymer left behind is the coating.
# Particle-particle contacts are on (the DEM default), so pellets resting on the floor pile up;
# the gas is prescribed, not solved: a cheap case for restart, sweep and drying-balance tests.
run:
  name: tube-spray
  end_time: 0.5
  coupling_dt: 1.0e-3
  output_interval: 0.01
  checkpoint_interval: 0.1   # a stopped run continues with: wurster run ... --restart
gas:
  density: 1.0595       # air at 60 degC (docs/models/drying.md, air properties)
  viscosity: 1.999e-5
  conductivity: 0.0288
grid:
  lower: [-0.03, -0.03, 0.0]
  upper: [0.03, 0.03, 1.0]
  cells: [6, 6, 50]
dem:
  substeps: 100
  insertion:
    model: lattice
    lattice: {count: [6, 6, 6], origin: [-0.0125, -0.0125, 0.05], spacing: [0.005, 0.005, 0.005]}
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  floor: {enabled: true, z: 0.0, restitution: 0.6}
cfd:
  backend: prescribed
  prescribed: {profile: pipe_poiseuille, mean_velocity: 5.0, pipe_radius: 0.025, temperature: 333.15}
coupling:
  drag: {model: schiller_naumann}
drying:
  enabled: true
  model: film
  initial_temperature: 293.15
  film: {solvent: water}
  spray: {rate: 18.0, polymer_fraction: 0.06}
