# At least one run at a time.
# expect: parallel-zero.yaml:4: parallel: value 0 is out of range: must be 1 to 64
name: parallel-zero
parallel: 0
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
