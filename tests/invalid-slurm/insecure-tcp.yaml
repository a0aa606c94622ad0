# slurm: --nodes 1
# expect: run.insecure_tcp: true would let anyone who reaches the coupler's port join the run
extends: ../integration/configs/coupled-ranks.yaml
run:
  endpoint: tcp://*:5555
  insecure_tcp: true
