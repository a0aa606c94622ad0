# Source: docs/cases.md, LAB CC drying runs, row "4": 175 g of 1.8 mm, 70 m3/h, 75 degC, 18 g/min 6 % HPMC.
# The base (run 2) with the row's values; shared assumptions in drying-base.yaml.
extends: drying-base.yaml
run:
  name: labcc-drying-4
  description: "LAB CC drying run 4: 175 g of 1.8 mm, 70 m3/h, 75 degC, 18 g/min 6 % HPMC"
cfd:
  fv:
    inlet_2: {flow_rate: 40.740, inner_radius: 0.008, outer_radius: 0.025}   # 0.582 x 70
    inlet_3: {flow_rate: 29.260, inner_radius: 0.025, outer_radius: 0.050}   # 0.418 x 70
