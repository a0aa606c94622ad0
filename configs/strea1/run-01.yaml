# Source: docs/cases.md, STREA-1 particle-motion runs, row 1: gap 10 mm, batch 200 g, tube 150 mm,
#   1749 um 200 g, 2665 um - g, tracer 1749 um, fluidization 73.3 m3/h, atomization 3.5 m3/h.
extends: base.yaml
run:
  name: strea1-run-01
  description: "STREA-1 run 1: gap 10 mm, 200 g of 1749 um, tube 150 mm, 73.3 / 3.5 m3/h"
geometry:
  strea1: {h_p: 0.010}
