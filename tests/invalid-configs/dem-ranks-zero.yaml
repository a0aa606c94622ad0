# expect: dem.ranks: value 0 is out of range: must be in [1, 4096]
dem:
  ranks: 0
