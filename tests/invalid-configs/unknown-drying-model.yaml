# expect: unknown-drying-model.yaml:5: drying.model
# expect: 'spouted'; valid: lumped_heat, film
drying:
  enabled: true
  model: spouted
