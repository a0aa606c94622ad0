# A tiny study for the tests (tests/integration/test_study.py): two short coupled runs of
# the 500-pellet box (tests/integration/configs/restart-bed.yaml) on one settled bed, made
# once by two dem-node --standalone steps and reused by both runs.
name: tiny
description: "Two tiny coupled runs on one settled bed (the tests' study)"
parallel: 2
beds:
  box500:
    steps:
      - preset: ../integration/configs/restart-bed.yaml
        set: {run.end_time: 0.01}
      # a second step starts from the first one's dem_state.h5 (as a relaxation would)
      - preset: ../integration/configs/restart-bed.yaml
        set: {run.end_time: 0.004}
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
