# expect: run.output.compression: value 10 is out of range: must be in [0, 9]
run:
  output:
    compression: 10
