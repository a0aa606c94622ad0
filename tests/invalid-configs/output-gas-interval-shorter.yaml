# expect: run.output.gas_interval: 0.005 s is shorter than run.output_interval (0.01 s); gas frames are written only with particle frames: give 0 (with every one) or at least 0.01 s
run:
  output_interval: 0.01
  output:
    gas_interval: 0.005
