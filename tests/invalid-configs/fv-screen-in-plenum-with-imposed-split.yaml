# expect: cfd.fv.screen.placement: plenum needs cfd.fv.distributor.split computed
# expect: got split 'imposed'
geometry: {vessel: strea1}
cfd:
  backend: fv
  fv:
    distributor: {enabled: true, split: imposed}
    screen: {enabled: true, placement: plenum}
