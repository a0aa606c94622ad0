# Source: docs/cases.md, STREA-1 particle-motion runs, row 4: gap 15 mm, batch 400 g, tube 150 mm,
#   1749 um 400 g, 2665 um - g, tracer 1749 um, fluidization 73.3 m3/h, atomization 3.5 m3/h.
extends: base.yaml
run:
  name: strea1-run-04
  description: "STREA-1 run 4: gap 15 mm, 400 g of 1749 um, tube 150 mm, 73.3 / 3.5 m3/h"
dem:
  insertion:
    fill: {mass: 0.400, vessel: {z_max: 0.150}}
