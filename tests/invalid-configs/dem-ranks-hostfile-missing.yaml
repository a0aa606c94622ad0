# expect: run.hostfile: '/nonexistent/wurster-hosts.txt' is not a file
run:
  hostfile: /nonexistent/wurster-hosts.txt
dem:
  ranks: 2
