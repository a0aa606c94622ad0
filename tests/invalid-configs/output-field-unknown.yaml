# expect: run.output.fields: 'gas.pressure' in 'gas.velocity, gas.pressure' is not an optional output array
# expect: gas.pressure_gradient
run:
  output:
    fields: "gas.velocity, gas.pressure"
