# expect: temperature-degc-as-kelvin.yaml:6: cfd.prescribed.temperature: value 60 is out of range: must be in [150, 1000] K
# 60 degC written as K.
cfd:
  backend: prescribed
  prescribed:
    temperature: 60
