# expect: temperature-infinite.yaml:5: cfd.prescribed.temperature: value .inf is not finite
cfd:
  backend: prescribed
  prescribed:
    temperature: .inf
