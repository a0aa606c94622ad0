# slurm: --nodes 1
# expect: run.hostfile: 'hosts.txt' is for mpirun; in a Slurm job the allocation gives the hosts
extends: ../integration/configs/coupled-ranks.yaml
run:
  hostfile: hosts.txt
