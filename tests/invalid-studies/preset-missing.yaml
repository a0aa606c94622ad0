# A preset path is relative to the study file and must exist.
# expect: preset-missing.yaml:6: runs[0].preset: 'no-such-preset.yaml': no such config file
name: preset-missing
runs:
  - name: a
    preset: no-such-preset.yaml
