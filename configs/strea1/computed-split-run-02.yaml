# (Not named run-NN.yaml: tests/CMakeLists.txt runs those as presets of docs/cases.md rows; this
# is run 2 with another distributor model, validated only.)
# STREA-1 run 2 (configs/strea1/run-02.yaml) with the fluidization air's split computed from
# the distributor (docs/models/distributor.md) instead of the imposed 58.2 %: one plenum
# under the open central base and the orifice ring (4 % open, Blevins' thick perforated
# plate), the wire-mesh screen's loss (Blevins K(Re)) counted over each part instead of as a
# porous cell layer, solved every coupling step against the gas pressure the bed makes above
# each part. The cfd-node log prints the split at every output time.
extends: run-02.yaml
run:
  name: strea1-run-02-computed-split
  description: "STREA-1 run 2 (base), distributor split computed from the plenum"
cfd:
  fv:
    distributor:
      split: computed
      ring_loss: perforated_plate
    screen:
      enabled: true
      placement: plenum
      model: blevins
