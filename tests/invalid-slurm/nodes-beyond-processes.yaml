# slurm: --nodes 5
# expect: --nodes 5: the run has only 4 processes (coupler, 2 dem-node ranks, cfd-node), one task each
extends: ../integration/configs/coupled-ranks.yaml
dem:
  ranks: 2
