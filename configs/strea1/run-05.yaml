# Source: docs/cases.md, STREA-1 particle-motion runs, row 5: gap 15 mm, batch 600 g, tube 150 mm,
#   1749 um 600 g, 2665 um - g, tracer 1749 um, fluidization 73.3 m3/h, atomization 3.5 m3/h.
extends: base.yaml
run:
  name: strea1-run-05
  description: "STREA-1 run 5: gap 15 mm, 600 g of 1749 um, tube 150 mm, 73.3 / 3.5 m3/h"
dem:
  insertion:
    fill: {mass: 0.600, vessel: {z_max: 0.200}}
