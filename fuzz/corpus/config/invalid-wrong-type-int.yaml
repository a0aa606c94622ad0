# expect: wrong-type-int.yaml:4: dem.substeps
# expect: expected an integer, got '2.5'
dem:
  substeps: 2.5
