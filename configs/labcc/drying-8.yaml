# Source: docs/cases.md, LAB CC drying runs, row "8 (water)": 175 g of 1.8 mm, 60 m3/h, 75 degC, 18 g/min pure water.
# The base (run 2) with the row's values; shared assumptions in drying-base.yaml.
extends: drying-base.yaml
run:
  name: labcc-drying-8
  description: "LAB CC drying run 8: 175 g of 1.8 mm, 60 m3/h, 75 degC, 18 g/min pure water"
drying:
  spray: {polymer_fraction: 0.0}   # pure water
