# Source: docs/cases.md, LAB CC drying runs, row "1": 175 g of 2.6 mm, 60 m3/h, 75 degC, 18 g/min 6 % HPMC.
# The base (run 2) with the row's values; shared assumptions in drying-base.yaml.
extends: drying-base.yaml
run:
  name: labcc-drying-1
  description: "LAB CC drying run 1: 175 g of 2.6 mm, 60 m3/h, 75 degC, 18 g/min 6 % HPMC"
dem:
  particle: {diameter: 2.6e-3}
