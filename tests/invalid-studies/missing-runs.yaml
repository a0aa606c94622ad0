# A study without runs.
# expect: missing-runs.yaml:3: runs: missing (required)
name: missing-runs
