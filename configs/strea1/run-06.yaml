# Source: docs/cases.md, STREA-1 particle-motion runs, row 6: gap 15 mm, batch 200 g, tube 100 mm,
#   1749 um 200 g, 2665 um - g, tracer 1749 um, fluidization 73.3 m3/h, atomization 3.5 m3/h.
extends: base.yaml
run:
  name: strea1-run-06
  description: "STREA-1 run 6: gap 15 mm, 200 g of 1749 um, tube 100 mm, 73.3 / 3.5 m3/h"
geometry:
  strea1: {h_t: 0.100}
