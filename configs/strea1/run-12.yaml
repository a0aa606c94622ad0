# Source: docs/cases.md, STREA-1 particle-motion runs, row 12: gap 15 mm, batch 200 g, tube 150 mm,
#   1749 um 100 g, 2665 um 100 g, tracer 2665 um, fluidization 80.3 m3/h, atomization 4.32 m3/h.
# Runs 11 and 12 differ only in the tracer's size; in a simulation every pellet is a
# tracer, so this is run 11's simulation (read the 2665 um pellets of its output).
extends: run-11.yaml
run:
  name: strea1-run-12
  description: "STREA-1 run 12: gap 15 mm, 100 g of 1749 um + 100 g of 2665 um, tube 150 mm, 80.3 / 4.32 m3/h"
