# expect: cfd.fv.nozzle.model: 'subgrid_jet' needs cfd.fv.distributor.enabled
cfd:
  backend: fv
  fv:
    inlet_1: {flow_rate: 1.0, inner_radius: 0.0, outer_radius: 0.003}
    nozzle: {model: subgrid_jet}
