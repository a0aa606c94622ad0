# Study: the drag law on the STREA-1 base case (run 2 of docs/cases.md), the five laws of
# libs/drag's registry named in docs/cases.md: Gidaspow (the presets' choice), Min,
# Hill-Koch-Ladd, Beetstra and Tang, all from one settled bed. Its seed, 2017, is neither of
# the base-case study's (2015, 2016): its Gidaspow run is then a third poured bed of the base
# case, not a repeat of one, and the base case's seed spread says how far apart the laws must
# be to differ.
#   wurster study configs/studies/drag-laws.yaml            (output: runs/drag-laws)
name: drag-laws
description: "STREA-1 run 2 with five drag laws: gidaspow, min, hill_koch_ladd, beetstra, tang"
parallel: 1
beds:
  bed-200g:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3}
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
  preset: ../strea1/run-02.yaml
  bed: bed-200g
  seeds: [2017]
runs:
  - name: gidaspow
    set: {coupling.drag.model: gidaspow}
  - name: min
    set: {coupling.drag.model: min}
  - name: hill-koch-ladd
    set: {coupling.drag.model: hill_koch_ladd}
  - name: beetstra
    set: {coupling.drag.model: beetstra}
  - name: tang
    set: {coupling.drag.model: tang}
