# Source: docs/cases.md, LAB CC drying runs, row "7": 175 g of 1.8 mm, 60 m3/h, 75 degC, 10 g/min 6 % HPMC.
# The base (run 2) with the row's values; shared assumptions in drying-base.yaml.
extends: drying-base.yaml
run:
  name: labcc-drying-7
  description: "LAB CC drying run 7: 175 g of 1.8 mm, 60 m3/h, 75 degC, 10 g/min 6 % HPMC"
drying:
  spray: {rate: 10.0}
