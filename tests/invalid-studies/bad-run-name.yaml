# A run name is a folder name.
# expect: bad-run-name.yaml:5: runs[0].name: 'a/b' is not a valid name (allowed: 1 to 100 letters, digits, '-', '_', '.'
name: bad-run-name
runs:
  - name: a/b
    preset: ../integration/configs/restart-bed.yaml
