# expect: unknown-scheme.yaml:3: run.scheme: unknown model 'staggered'; valid: sequential, parallel
run:
  scheme: staggered
