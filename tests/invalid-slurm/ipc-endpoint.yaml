# slurm: --nodes 1
# expect: run.endpoint: 'ipc:///tmp/wurster-slurm-test.sock' does not reach other hosts
extends: ../integration/configs/coupled-ranks.yaml
run:
  endpoint: ipc:///tmp/wurster-slurm-test.sock
