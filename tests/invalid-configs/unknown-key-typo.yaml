# expect: unknown-key-typo.yaml:5: dem.flor
# expect: did you mean 'dem.floor'?
dem:
  substeps: 10
  flor: {z: 0.0}
