# Seeds are integers >= 0 (dem.insertion.seed).
# expect: negative-seed.yaml:7: runs[0].seeds[1]: value -1 is out of range: must be >= 0
name: negative-seed
runs:
  - name: a
    preset: ../integration/configs/restart-bed.yaml
    seeds: [7, -1]
