# An override of a key the run config does not have.
# expect: override-unknown-key.yaml:7: runs[0] 'a': set.coupling.drag.modle
name: override-unknown-key
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
    set: {coupling.drag.modle: gidaspow}
