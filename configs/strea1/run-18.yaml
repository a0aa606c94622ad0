# Source: docs/cases.md, STREA-1 particle-motion runs, row 18: gap 15 mm, batch 200 g, tube 150 mm,
#   1749 um 200 g, 2665 um - g, tracer 1749 um, fluidization 73.3 m3/h, atomization 4.54 m3/h.
extends: base.yaml
run:
  name: strea1-run-18
  description: "STREA-1 run 18: gap 15 mm, 200 g of 1749 um, tube 150 mm, 73.3 / 4.54 m3/h"
cfd:
  fv:
    distributor: {atomization_flow: 4.54}
