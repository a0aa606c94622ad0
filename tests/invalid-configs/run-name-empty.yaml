# expect: run-name-empty.yaml:5: run.name: value '' is empty
# expect: it must be a plain file name
# With --overwrite an empty name made runs/ itself the run directory, and removed it.
run:
  name: ""
