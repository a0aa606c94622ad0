# slurm: --nodes 2 --ntasks-per-node 4
# expect: dem.ranks: value 8: the run's 10 processes (coupler, 8 dem-node ranks, cfd-node) do not fit --nodes 2 x --ntasks-per-node 4 = 8 tasks
extends: ../integration/configs/coupled-ranks.yaml
dem:
  ranks: 8
