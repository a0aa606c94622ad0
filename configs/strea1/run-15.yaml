# Source: docs/cases.md, STREA-1 particle-motion runs, row 15: gap 15 mm, batch 200 g, tube 150 mm,
#   1749 um 200 g, 2665 um - g, tracer 1749 um, fluidization 65.8 m3/h, atomization 3.5 m3/h.
extends: base.yaml
run:
  name: strea1-run-15
  description: "STREA-1 run 15: gap 15 mm, 200 g of 1749 um, tube 150 mm, 65.8 / 3.5 m3/h"
cfd:
  fv:
    distributor: {fluidization_flow: 65.8}
