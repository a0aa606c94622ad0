# A bed step must write the dem_state.h5 the next step or the runs start from.
# expect: bed-without-state.yaml:7: beds.b.steps[0]: dem.write_state is false
name: bed-without-state
beds:
  b:
    steps:
      - preset: ../integration/configs/restart-bed.yaml
        set: {dem.write_state: false}
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
    bed: b
