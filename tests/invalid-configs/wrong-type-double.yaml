# expect: wrong-type-double.yaml:4: run.end_time
# expect: expected a number (double), got 'ten'
run:
  end_time: ten
