# expect: cfd.ranks: value 0 is out of range: must be in [1, 4096]
cfd:
  ranks: 0
