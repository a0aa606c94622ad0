# expect: mapping-parameter-of-other-mapping.yaml:5: coupling.gaussian.sigma
# expect: applies only when coupling.mapping is 'gaussian' (it is 'pcm')
coupling:
  mapping: pcm
  gaussian: {sigma: 0.002}
