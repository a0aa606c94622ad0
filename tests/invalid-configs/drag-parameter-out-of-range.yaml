# expect: coupling.drag.gidaspow.switch_gas_fraction
# expect: must be in [0.4, 1]
coupling:
  drag:
    model: gidaspow
    gidaspow: {switch_gas_fraction: 0.2}
