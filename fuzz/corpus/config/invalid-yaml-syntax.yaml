# expect: yaml-syntax.yaml:5: YAML syntax error
run:
  end_time: 1.0
  name: [unclosed
