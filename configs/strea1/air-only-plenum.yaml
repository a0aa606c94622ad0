# STREA-1 air only (configs/strea1/air-only.yaml) with the fluidization air's split computed
# from the distributor instead of imposed (docs/models/distributor.md): one plenum under the
# open central base (D_i..D_b, 2,011 mm2) and the orifice ring (D_b..D_c on the bowl's slope,
# 9,219 mm2, 4 % open: Blevins' thick perforated plate, K = 924), the wire-mesh screen
# (a = 0.36, aperture 0.25 mm, Blevins K(Re)) over both counted in each part's loss, solved
# every coupling step against the gas pressure above each part. Run:
#   build/bin/cfd-node --standalone configs/strea1/air-only-plenum.yaml --output runs/strea1-air-plenum
# and read the "distributor split computed" lines of the summary.
extends: air-only.yaml
run:
  name: strea1-air-only-plenum
cfd:
  fv:
    distributor:
      split: computed
      ring_loss: perforated_plate
    screen:
      enabled: true
      placement: plenum
      model: blevins
