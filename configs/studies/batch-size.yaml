# Study: batch size, the STREA-1 rows that vary it (docs/cases.md, STREA-1 particle-motion
# runs 2, 4 and 5: 200, 400 and 600 g of 1749 um). Each batch has its own settled bed,
# filled as its run preset fills it (mass and fill height), then relaxed.
#   wurster study configs/studies/batch-size.yaml           (output: runs/batch-size)
name: batch-size
description: "STREA-1 runs 2, 4, 5: batches of 200, 400 and 600 g"
parallel: 1
beds:
  bed-200g:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3}
  bed-400g:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3, dem.insertion.fill.mass: 0.400,
              dem.insertion.fill.vessel.z_max: 0.150}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3}
  bed-600g:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3, dem.insertion.fill.mass: 0.600,
              dem.insertion.fill.vessel.z_max: 0.200}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3}
# Output (docs/studies.md, "Disk": about 0.07 GB per simulated second of run 2 instead of
# 0.69 GB): positions every 0.01 s (what the analysis needs: at 0.02 s it misses a sixth of
# the spray passes) as 32-bit floats, gzip level 1, no velocities (only the velocity map
# reads them); the gas every 0.1 s, velocity and gas fraction only (the analysis reads no
# gas).
defaults:
  set: {run.output.precision: single, run.output.compression: 1, run.output.gas_interval: 0.1,
        run.output.particle_velocity: false,
        run.output.fields: "gas.velocity, gas.gas_fraction"}
  seeds: [2015]
runs:
  - name: run-02-200g
    preset: ../strea1/run-02.yaml
    bed: bed-200g
  - name: run-04-400g
    preset: ../strea1/run-04.yaml
    bed: bed-400g
  - name: run-05-600g
    preset: ../strea1/run-05.yaml
    bed: bed-600g
