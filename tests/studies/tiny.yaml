# A tiny study for the tests (tests/integration/test_study.py): two short coupled runs of
# the 500-pellet box (tests/integration/configs/restart-bed.yaml) on one settled bed, made
# once by a dem-node --standalone step and reused by both runs.
name: tiny
description: "Two tiny coupled runs on one settled bed (the tests' study)"
parallel: 2
beds:
  box500:
    steps:
      - preset: ../integration/configs/restart-bed.yaml
        set: {run.end_time: 0.01}
defaults:
  preset: ../integration/configs/restart-bed.yaml
  bed: box500
  end_time: 0.02
  set: {drying.enabled: false}
  seeds: [7]
runs:
  - name: gidaspow
    set: {coupling.drag.model: gidaspow}
  - name: wen-yu
    set: {coupling.drag.model: wen_yu}
