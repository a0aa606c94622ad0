# Minimum fluidization velocity from a pressure-drop curve (issue 5, coupled verification):
# a bed of 2,560 pellets (1.75 mm, 1500 kg/m3) in a 28 mm square duct, through the real
# processes with fv; the inlet flow ramps from 0 up to 1.2 m/s superficial (Wen-Yu U_mf:
# 0.688 m/s, docs/models/gas.md, Wen-Yu U_mf), holds, and ramps back down to 0 (cfd.fv.ramp). The pellets
# start as a random fill (not a lattice: a cubic lattice exactly as wide as the duct, with
# its layers in step with the 7 mm cells, rose as one crystal piston until a layer crossed
# a cell face, then hovered there for the whole hold, never fluidized, and left a
# falling branch that measured the lattice again); they settle during the first ~0.1 s
# at low flow, fluidize in the hold and settle again into the random packing that the
# falling branch of the curve measures. test_umf_ramp.py reads U_mf from it.
# The pellets are smooth spheres (sliding friction 0.1 between pellets and with the walls,
# as for glass beads), the particles of the U_mf data behind Wen-Yu: its constants imply a
# gas fraction at minimum fluidization of about 0.38-0.42 for spheres (1/eps^3 = 14 and
# (1 - eps)/eps^3 = 11), which such a bed reaches (0.425 measured). With the MCC friction of
# the coater (0.38 / 0.6, the defaults) the same bed settles at 0.446 and Ergun for that
# packing puts U_mf 24-28 % above Wen-Yu; the coupling follows Ergun for either packing
# (bench/run-coupled-verification.sh runs both).
run:
  name: umf-ramp
  end_time: 1.0
  coupling_dt: 1.0e-4
  output_interval: 0.005
gas: {density: 1.2041, viscosity: 1.813e-5}
grid:
  lower: [-0.014, -0.014, 0.0]
  upper: [0.014, 0.014, 0.14]
  cells: [4, 4, 20]
dem:
  substeps: 10
  insertion:
    model: fill
    seed: 1
    fill:
      region: box
      box: {lower: [-0.014, -0.014, 0.0], upper: [0.014, 0.014, 0.045]}
      target: count
      count: 2560
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  contact:
    particle_particle: {friction: 0.1}
    particle_wall: {friction: 0.1}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-0.014, -0.014, 0.0], upper: [0.014, 0.014, 0.14]}
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 3.38688}
    ramp: {up_time: 0.3, hold_time: 0.2, down_time: 0.5}
coupling:
  drag: {model: gidaspow}
