# Study: binary mixtures of 1749 and 2665 um pellets, 25, 50 and 75 % large by mass, the
# STREA-1 rows 9, 11 and 13 (docs/cases.md, STREA-1 particle-motion runs; 200 g, fluidization
# 80.3 m3/h, atomization 4.32 m3/h). The table has a row per size class: cycle time,
# spray-zone residence and entrance distance of the small and of the large pellets. Each
# mixture has its own settled bed, poured with its size distribution.
#   wurster study configs/studies/mixtures.yaml             (output: runs/mixtures)
name: mixtures
description: "STREA-1 runs 9, 11, 13: 25, 50 and 75 % (mass) of 2665 um pellets among 1749 um"
parallel: 1
beds:
  large-25:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.insertion.size.model: mixture,
              dem.insertion.size.mixture.diameters: "1.749e-3, 2.665e-3",
              dem.insertion.size.mixture.mass_fractions: "0.75, 0.25"}
      - preset: ../strea1/settle-200g-final.yaml
  large-50:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.insertion.size.model: mixture,
              dem.insertion.size.mixture.diameters: "1.749e-3, 2.665e-3",
              dem.insertion.size.mixture.mass_fractions: "0.5, 0.5"}
      - preset: ../strea1/settle-200g-final.yaml
  large-75:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.insertion.size.model: mixture,
              dem.insertion.size.mixture.diameters: "1.749e-3, 2.665e-3",
              dem.insertion.size.mixture.mass_fractions: "0.25, 0.75"}
      - preset: ../strea1/settle-200g-final.yaml
# Output (docs/studies.md, "Disk": about 0.07 GB per simulated second of run 2 instead of
# 0.69 GB): positions every 0.01 s (what the analysis needs: at 0.02 s it misses a sixth of
# the spray passes) as 32-bit floats, gzip level 1, no velocities (only the velocity map
# reads them); the gas every 0.1 s, velocity and gas fraction only (the analysis reads no
# gas).
# End time 6 s: 4.5-5.5 s of steady circulation (steady from 0.5-1.5 s in the base case),
# about one cycle per pellet. Enough for what the comparison reads first, the flows between the
# regions (Little's law: tube entries, hold-ups, and the residence per visit, intervals from
# batch means over the window) and the spray-zone passes; the closed-cycle and Kaplan-Meier
# means need longer runs (their cycles of some 5 s are mostly still open at the end: the
# table says so). Raise end_time and run the study again to extend every run from its
# checkpoints.
defaults:
  end_time: 6.0
  set: {run.output.precision: single, run.output.compression: 1, run.output.gas_interval: 0.1,
        run.output.particle_velocity: false,
        run.output.fields: "gas.velocity, gas.gas_fraction"}
  seeds: [2015]
runs:
  - name: run-09-large-25
    preset: ../strea1/run-09.yaml
    bed: large-25
  - name: run-11-large-50
    preset: ../strea1/run-11.yaml
    bed: large-50
  - name: run-13-large-75
    preset: ../strea1/run-13.yaml
    bed: large-75
