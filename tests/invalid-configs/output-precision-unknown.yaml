# expect: run.output.precision: unknown model 'float16'; valid: double, single
run:
  output:
    precision: float16
