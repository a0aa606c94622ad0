# slurm: --nodes 0
# expect: --nodes: value 0 is not a node count (at least 1)
extends: ../integration/configs/coupled-ranks.yaml
