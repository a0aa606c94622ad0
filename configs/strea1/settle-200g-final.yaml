# STREA-1 initial bed, step 2 of 2: the bed of settle-200g.yaml (its dem_state.h5: positions,
# spin, contact springs) relaxed for 0.05 s with the real MCC coefficients (docs/models/contact.md,
# material data: e 0.85 pp / 0.6 pw; EPSD rolling as in step 1), so the saved bed is at rest
# under the law the coupled runs use (a coupled run with CDT rolling will jitter from the
# first step whatever the bed, docs/models/contact.md, rolling resistance). Its dem_state.h5 is the bed for coupled runs:
#   build/bin/dem-node --standalone configs/strea1/settle-200g-final.yaml --output runs/strea1-bed-200g
#   dem: {insertion: {model: bed_file, bed_file: {path: runs/strea1-bed-200g/dem_state.h5}}}
# Everything else as settle-200g.yaml.
run:
  name: strea1-bed-200g
  end_time: 0.05
  coupling_dt: 2.0e-3
  output_interval: 0.01
grid:
  lower: [-0.125, -0.125, 0.0]
  upper: [0.125, 0.125, 0.4]
geometry:
  vessel: strea1
  strea1: {h_t: 0.150, h_p: 0.015}
dem:
  substeps: 141   # 2e-3 s / 141 = 1.42e-5 s, as settle-200g.yaml
  threads: 0
  max_impact_speed: 1.5
  neighbor: {skin: 2.5e-4, sort_interval: 20}
  insertion:
    model: bed_file
    bed_file: {path: runs/strea1-settle-200g/dem_state.h5}
  particle: {diameter: 1.75e-3, density: 1500.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3}
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: epsd
    particle_particle: {restitution: 0.85, friction: 0.38, rolling_friction: 0.45}
    particle_wall: {restitution: 0.6, friction: 0.6, rolling_friction: 0.45}
