# Source: docs/cases.md, LAB CC drying runs, row "3": 175 g of 1.8 mm, 50 m3/h, 75 degC, 18 g/min 6 % HPMC.
# The base (run 2) with the row's values; shared assumptions in drying-base.yaml.
extends: drying-base.yaml
run:
  name: labcc-drying-3
  description: "LAB CC drying run 3: 175 g of 1.8 mm, 50 m3/h, 75 degC, 18 g/min 6 % HPMC"
cfd:
  fv:
    inlet_2: {flow_rate: 29.100, inner_radius: 0.008, outer_radius: 0.025}   # 0.582 x 50
    inlet_3: {flow_rate: 20.900, inner_radius: 0.025, outer_radius: 0.050}   # 0.418 x 50
