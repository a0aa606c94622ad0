# expect: geometry-key-of-other-vessel.yaml:5: geometry.lab_cc.h_t
# expect: applies only when geometry.vessel is 'lab_cc' (it is 'strea1')
geometry:
  vessel: strea1
  lab_cc: {h_t: 0.06}
