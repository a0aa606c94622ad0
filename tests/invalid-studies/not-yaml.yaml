# A file that is not YAML.
# expect: not-yaml.yaml:6: not valid YAML
name: not-yaml
runs:
  - name: [a
