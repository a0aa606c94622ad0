# Study: the STREA-1 base case (run 2 of docs/cases.md, STREA-1 particle-motion runs) with
# two seeds, i.e. two independently poured beds: the spread between them shows how much of
# a difference between runs is the bed's randomness.
#   wurster study configs/studies/base-case.yaml            (output: runs/base-case)
# End time 12 s: the settled bed circulates steadily from 0.5-1.5 s on (the steady starts
# the analysis found in the first 2.8 and 6.3 s of seed 2015), which leaves at least 10 s of
# steady circulation, about two cycles per pellet at a mean cycle of some 5.5 s; raise
# end_time and run the study again to extend both runs from their checkpoints.
name: base-case
description: "STREA-1 run 2 (base case: 200 g of 1749 um, gap 15 mm, tube 150 mm, Gidaspow drag), two seeds"
parallel: 1
beds:
  # configs/strea1/settle-200g.yaml (poured with settling tricks), then
  # settle-200g-final.yaml (relaxed with the real coefficients), with run 2's pellet size.
  bed-200g:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3}
# Output (docs/studies.md, "Disk": about 1.5 GB per run of 12 s instead of 8.2 GB):
# positions every 0.01 s (what the analysis needs: at 0.02 s it misses a sixth of the spray
# passes) and velocities (for the velocity map of the reference run) as 32-bit floats,
# gzip level 1; the gas every 0.1 s, velocity and gas fraction only (the analysis reads no
# gas).
defaults:
  set: {run.output.precision: single, run.output.compression: 1, run.output.gas_interval: 0.1,
        run.output.fields: "gas.velocity, gas.gas_fraction"}
runs:
  - name: run-02
    preset: ../strea1/run-02.yaml
    bed: bed-200g
    seeds: [2015, 2016]
    end_time: 12.0
