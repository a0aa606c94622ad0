# expect: run-name-not-utf8.yaml:4: run.name: the text is not valid UTF-8 (bad byte 0xff at byte 3)
# A name that is not UTF-8 makes a folder no tool can show.
run:
  name: runÿ1
