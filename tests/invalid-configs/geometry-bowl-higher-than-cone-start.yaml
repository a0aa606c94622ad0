# expect: geometry.strea1.h_d: bowl height 0.03 m must be > 0 and not exceed h_0 = 0.02 m
geometry:
  vessel: strea1
  strea1: {h_d: 0.03}
