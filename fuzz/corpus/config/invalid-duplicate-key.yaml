# expect: duplicate-key.yaml:5: run.end_time
# expect: duplicate key 'end_time' (first given at line 4)
run:
  end_time: 1.0
  end_time: 2.0
