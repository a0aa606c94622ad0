# Source: docs/cases.md, LAB CC drying runs, row "2": 175 g of 1.8 mm, 60 m3/h, 75 degC, 18 g/min 6 % HPMC.
# The base values; shared assumptions in drying-base.yaml.
extends: drying-base.yaml
run:
  name: labcc-drying-2
  description: "LAB CC drying run 2: 175 g of 1.8 mm, 60 m3/h, 75 degC, 18 g/min 6 % HPMC"
