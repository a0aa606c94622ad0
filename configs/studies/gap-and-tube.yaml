# Study: partition gap and tube length, the STREA-1 rows that vary them (docs/cases.md,
# STREA-1 particle-motion runs 1, 2, 3: gap 10, 15, 20 mm at a 150 mm tube; runs 6 and 7:
# tube 100 and 200 mm at a 15 mm gap). The tube is a wall of the bed, so each geometry has
# its own settled bed, poured and relaxed in that vessel.
#   wurster study configs/studies/gap-and-tube.yaml         (output: runs/gap-and-tube)
name: gap-and-tube
description: "STREA-1 runs 1, 2, 3 (gap 10/15/20 mm) and 6, 7 (tube 100/200 mm)"
parallel: 1
beds:
  gap-10:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3, geometry.strea1.h_p: 0.010}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3, geometry.strea1.h_p: 0.010}
  gap-15:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3}
  gap-20:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3, geometry.strea1.h_p: 0.020}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3, geometry.strea1.h_p: 0.020}
  tube-100:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3, geometry.strea1.h_t: 0.100}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3, geometry.strea1.h_t: 0.100}
  tube-200:
    steps:
      - preset: ../strea1/settle-200g.yaml
        set: {dem.particle.diameter: 1.749e-3, geometry.strea1.h_t: 0.200}
      - preset: ../strea1/settle-200g-final.yaml
        set: {dem.particle.diameter: 1.749e-3, geometry.strea1.h_t: 0.200}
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
  - name: run-01-gap-10mm
    preset: ../strea1/run-01.yaml
    bed: gap-10
  - name: run-02-gap-15mm
    preset: ../strea1/run-02.yaml
    bed: gap-15
  - name: run-03-gap-20mm
    preset: ../strea1/run-03.yaml
    bed: gap-20
  - name: run-06-tube-100mm
    preset: ../strea1/run-06.yaml
    bed: tube-100
  - name: run-07-tube-200mm
    preset: ../strea1/run-07.yaml
    bed: tube-200
