# slurm: --partition "short long"
# expect: --partition: 'short long' is not a partition name
extends: ../integration/configs/coupled-ranks.yaml
dem:
  ranks: 2
