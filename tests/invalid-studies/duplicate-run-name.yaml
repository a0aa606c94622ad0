# Two runs of one name would share a folder.
# expect: duplicate-run-name.yaml:7: runs[1].name: 'a' names a second run; run names are unique
name: duplicate-run-name
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
  - name: a
    preset: ../integration/configs/restart-bed.yaml
