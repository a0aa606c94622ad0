# expect: cfd.fv.distributor.split: computed needs a loss on the open central base
# expect: cfd.fv.screen.placement plenum, or cfd.fv.distributor.central_loss_coefficient > 0
geometry: {vessel: strea1}
cfd:
  backend: fv
  fv:
    distributor: {enabled: true, split: computed}
    screen: {enabled: true, placement: grid}
