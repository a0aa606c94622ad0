# Source: docs/cases.md, STREA-1 particle-motion runs, row 8: gap 15 mm, batch 200 g, tube 150 mm,
#   1749 um - g, 2665 um 200 g, tracer 2665 um, fluidization 80.3 m3/h, atomization 4.32 m3/h.
extends: base.yaml
run:
  name: strea1-run-08
  description: "STREA-1 run 8: gap 15 mm, 200 g of 2665 um, tube 150 mm, 80.3 / 4.32 m3/h"
dem:
  particle: {diameter: 2.665e-3}
cfd:
  fv:
    distributor: {fluidization_flow: 80.3, atomization_flow: 4.32}
