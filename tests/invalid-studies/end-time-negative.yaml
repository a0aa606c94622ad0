# The end time is a simulated time > 0.
# expect: end-time-negative.yaml:7: runs[0].end_time: value -2 is out of range: must be > 0 s
name: end-time-negative
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
    end_time: -2
