# expect: fv-unknown-screen-model.yaml:7: cfd.fv.screen.model
# expect: unknown model 'idelchik'; valid: blevins, perry
geometry: {vessel: strea1}
cfd:
  backend: fv
  fv:
    screen: {enabled: true, model: idelchik}
    distributor: {enabled: true}
