# expect: drying.film.ranz_marshall.coefficient
# expect: applies only when drying.film.transfer is 'ranz_marshall' (it is 'gunn')
drying:
  enabled: true
  model: film
  film:
    transfer: gunn
    ranz_marshall: {coefficient: 1.2}
