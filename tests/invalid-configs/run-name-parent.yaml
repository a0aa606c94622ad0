# expect: run-name-parent.yaml:4: run.name: value '../elsewhere' contains '/'
# A name with ../ would put the run directory outside runs/.
run:
  name: ../elsewhere
