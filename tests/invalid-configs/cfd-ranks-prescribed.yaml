# Only the fv gas solver runs over MPI ranks (docs/parallel-cfd.md).
# expect: cfd.ranks: value 2 needs cfd.backend fv (got 'prescribed')
# expect: set cfd.ranks: 1
cfd:
  backend: prescribed
  ranks: 2
