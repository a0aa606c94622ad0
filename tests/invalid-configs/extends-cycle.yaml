# expect: extends-cycle.yaml:3: extends: refused: the files extend each other in a cycle
# expect: extends-cycle.yaml -> 
extends: extends-cycle.yaml
run: {name: loop}
