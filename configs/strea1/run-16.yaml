# Source: docs/cases.md, STREA-1 particle-motion runs, row 16: gap 15 mm, batch 200 g, tube 150 mm,
#   1749 um 200 g, 2665 um - g, tracer 1749 um, fluidization 80.3 m3/h, atomization 3.5 m3/h.
extends: base.yaml
run:
  name: strea1-run-16
  description: "STREA-1 run 16: gap 15 mm, 200 g of 1749 um, tube 150 mm, 80.3 / 3.5 m3/h"
cfd:
  fv:
    distributor: {fluidization_flow: 80.3}
