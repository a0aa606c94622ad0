# expect: wrong-type-bool.yaml:4: drying.enabled
# expect: expected true or false
drying:
  enabled: yes
