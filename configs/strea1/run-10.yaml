# Source: docs/cases.md, STREA-1 particle-motion runs, row 10: gap 15 mm, batch 200 g, tube 150 mm,
#   1749 um 150 g, 2665 um 50 g, tracer 2665 um, fluidization 80.3 m3/h, atomization 4.32 m3/h.
# Runs 9 and 10 differ only in the tracer's size; in a simulation every pellet is a
# tracer, so this is run 9's simulation (read the 2665 um pellets of its output).
extends: run-09.yaml
run:
  name: strea1-run-10
  description: "STREA-1 run 10: gap 15 mm, 150 g of 1749 um + 50 g of 2665 um, tube 150 mm, 80.3 / 4.32 m3/h"
