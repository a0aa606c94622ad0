# Source: docs/cases.md, LAB CC drying runs, row "6": 175 g of 2.6 mm, 60 m3/h, 90 degC, 18 g/min 6 % HPMC.
# The base (run 2) with the row's values; shared assumptions in drying-base.yaml.
extends: drying-base.yaml
run:
  name: labcc-drying-6
  description: "LAB CC drying run 6: 175 g of 2.6 mm, 60 m3/h, 90 degC, 18 g/min 6 % HPMC"
dem:
  particle: {diameter: 2.6e-3}
gas: {density: 0.9720, viscosity: 2.1307e-05, conductivity: 0.03098}  # dry air, 90 degC, 1 atm
cfd:
  fv:
    temperature: 363.15
    inlet_temperature: 363.15
