# Source: docs/cases.md, LAB CC drying runs, row "5": 175 g of 2.6 mm, 60 m3/h, 60 degC, 18 g/min 6 % HPMC.
# The base (run 2) with the row's values; shared assumptions in drying-base.yaml.
extends: drying-base.yaml
run:
  name: labcc-drying-5
  description: "LAB CC drying run 5: 175 g of 2.6 mm, 60 m3/h, 60 degC, 18 g/min 6 % HPMC"
dem:
  particle: {diameter: 2.6e-3}
gas: {density: 1.0595, viscosity: 1.9988e-05, conductivity: 0.02877}  # dry air, 60 degC, 1 atm
cfd:
  fv:
    temperature: 333.15
    inlet_temperature: 333.15
