# slurm: --time 2h
# expect: --time: '2h' is not a Slurm time limit (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS)
extends: ../integration/configs/coupled-ranks.yaml
dem:
  ranks: 2
