# expect: flow-rate-infinite.yaml:7: cfd.fv.inlet_1.flow_rate: value .inf is not finite
cfd:
  backend: fv
  fv:
    inlet_1:
      outer_radius: 0.05
      flow_rate: .inf
