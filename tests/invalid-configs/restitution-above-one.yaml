# expect: restitution-above-one.yaml:5: dem.floor.restitution
# expect: must be in (0, 1]
dem:
  floor:
    restitution: 1.2
