# A run's bed must be one of the study's beds.
# expect: unknown-bed.yaml:11: runs[0].bed: 'bed-400g' is not a bed of this study (allowed: none, bed-200g)
name: unknown-bed
beds:
  bed-200g:
    steps:
      - preset: ../integration/configs/restart-bed.yaml
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
    bed: bed-400g
