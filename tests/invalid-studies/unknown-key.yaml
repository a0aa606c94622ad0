# A misspelt run key is refused naming the file, line and key, and what is allowed.
# expect: unknown-key.yaml:7: runs[0].sett: unknown key (allowed here: name, preset, set, seeds, end_time, bed, description)
name: unknown-key
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
    sett: {coupling.drag.model: gidaspow}
