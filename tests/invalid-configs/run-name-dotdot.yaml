# expect: run-name-dotdot.yaml:4: run.name: value '..' is '..', which names a folder
# runs/.. is the working directory itself.
run:
  name: ..
