# set: is a map KEY: VALUE, not a list of KEY=VALUE words.
# expect: set-as-list.yaml:7: runs[0].set: expected a map KEY: VALUE (as wurster run --set KEY=VALUE), got a list
name: set-as-list
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
    set: ["coupling.drag.model=gidaspow"]
