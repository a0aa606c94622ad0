# expect: fv-unknown-pressure-solver.yaml:5: cfd.fv.pressure_solver
# expect: unknown model 'petsc'; valid: cg, hypre
cfd:
  backend: fv
  fv: {pressure_solver: petsc}
