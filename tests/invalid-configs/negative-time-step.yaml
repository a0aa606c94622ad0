# expect: negative-time-step.yaml:4: run.coupling_dt
# expect: must be in (0, 1000000] s
run:
  coupling_dt: -1.0e-3
