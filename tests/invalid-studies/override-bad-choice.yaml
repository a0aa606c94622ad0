# An override's value is checked as wurster check checks it: the message names the study
# file's line, the key, the value and the allowed choices.
# expect: override-bad-choice.yaml:10: runs[0] 'a': set.coupling.drag.model:
# expect: 'gidaspw'
# expect: hill_koch_ladd
name: override-bad-choice
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
    set: {coupling.drag.model: gidaspw}
