# slurm: --cpus-per-task 2 --set dem.threads=4
# expect: --set dem.threads=4: every task runs --cpus-per-task (2) threads
extends: ../integration/configs/coupled-ranks.yaml
dem:
  ranks: 2
