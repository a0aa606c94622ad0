# expect: unknown-backend.yaml:4: cfd.backend
# expect: valid: prescribed
cfd:
  backend: openfoam
