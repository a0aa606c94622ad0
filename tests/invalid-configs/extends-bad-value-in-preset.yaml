# A preset that overrides one key of its base wrongly: the error names this file and line.
# expect: extends-bad-value-in-preset.yaml:5: geometry.strea1.h_p: value -0.01 is out of range
extends: ../../configs/strea1/base.yaml
geometry:
  strea1: {h_p: -0.01}
