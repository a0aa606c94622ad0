# Study: coating growth of small and large pellets in the LAB CC coater, the coating
# mixtures of docs/cases.md section 2 (configs/labcc/coating-25/50/75.yaml: 25, 50, 75 % of
# 2694 um pellets among 1768 um, 180 g). The table's growth columns give, per size class,
# the growth ratio to the small pellets from the growth model (spray residence, cycle time
# and entrance distance) and from the coating actually deposited on them.
# The beds: each mixture poured into the LAB CC vessel as its preset fills it, with the
# settling tricks of configs/strea1/settle-200g.yaml (restitution 0.3, pellet-wall friction
# 0.1, EPSD rolling: a pour that comes to rest sooner, see the comments there), then relaxed
# for 0.05 s with the preset's own coefficients as settle-200g-final.yaml does.
#   wurster study configs/studies/coating-growth.yaml       (output: runs/coating-growth)
name: coating-growth
description: "LAB CC coating 25/50/75 % large: growth per size class, model and deposited"
parallel: 1
beds:
  coating-25:
    steps:
      - preset: ../labcc/coating-25.yaml
        set: {run.end_time: 0.6, dem.contact.rolling: epsd,
              dem.contact.particle_particle.restitution: 0.3,
              dem.contact.particle_wall.restitution: 0.3,
              dem.contact.particle_wall.friction: 0.1}
      - preset: ../labcc/coating-25.yaml
        set: {run.end_time: 0.05, dem.contact.rolling: epsd}
  coating-50:
    steps:
      - preset: ../labcc/coating-50.yaml
        set: {run.end_time: 0.6, dem.contact.rolling: epsd,
              dem.contact.particle_particle.restitution: 0.3,
              dem.contact.particle_wall.restitution: 0.3,
              dem.contact.particle_wall.friction: 0.1}
      - preset: ../labcc/coating-50.yaml
        set: {run.end_time: 0.05, dem.contact.rolling: epsd}
  coating-75:
    steps:
      - preset: ../labcc/coating-75.yaml
        set: {run.end_time: 0.6, dem.contact.rolling: epsd,
              dem.contact.particle_particle.restitution: 0.3,
              dem.contact.particle_wall.restitution: 0.3,
              dem.contact.particle_wall.friction: 0.1}
      - preset: ../labcc/coating-75.yaml
        set: {run.end_time: 0.05, dem.contact.rolling: epsd}
# Output (docs/studies.md, "Disk"): particles every 0.01 s as 32-bit floats, gzip level 1,
# with their coating mass (the measured growth), no velocity (only the velocity map reads
# it) and no other drying column; the gas every 0.1 s, velocity, gas fraction, temperature
# and vapour (the analysis reads no gas).
defaults:
  set: {run.output.precision: single, run.output.compression: 1, run.output.gas_interval: 0.1,
        run.output.particle_velocity: false,
        run.output.fields: "particles.coating_mass, gas.velocity, gas.gas_fraction, gas.temperature, gas.vapour_fraction"}
  seeds: [2015]
runs:
  - name: coating-25
    preset: ../labcc/coating-25.yaml
    bed: coating-25
  - name: coating-50
    preset: ../labcc/coating-50.yaml
    bed: coating-50
  - name: coating-75
    preset: ../labcc/coating-75.yaml
    bed: coating-75
