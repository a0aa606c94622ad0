# Source: docs/cases.md, STREA-1 particle-motion runs, row 13: gap 15 mm, batch 200 g, tube 150 mm,
#   1749 um 50 g, 2665 um 150 g, tracer 1749 um, fluidization 80.3 m3/h, atomization 4.32 m3/h.
extends: base.yaml
run:
  name: strea1-run-13
  description: "STREA-1 run 13: gap 15 mm, 50 g of 1749 um + 150 g of 2665 um, tube 150 mm, 80.3 / 4.32 m3/h"
dem:
  insertion:
    size:
      model: mixture
      mixture: {diameters: "1.749e-3, 2.665e-3", mass_fractions: "0.25, 0.75"}
cfd:
  fv:
    distributor: {fluidization_flow: 80.3, atomization_flow: 4.32}
