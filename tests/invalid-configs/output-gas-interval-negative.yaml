# expect: run.output.gas_interval: value -0.1 is out of range
run:
  output:
    gas_interval: -0.1
