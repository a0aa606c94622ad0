# expect: run.hostfile: '/nonexistent/wurster-hosts.txt' is not a file
run:
  hostfile: /nonexistent/wurster-hosts.txt
cfd:
  backend: fv
  ranks: 2
