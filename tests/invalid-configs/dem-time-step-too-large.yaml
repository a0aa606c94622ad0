# expect: dem.substeps: value 2 (with run.coupling_dt = 0.001 s) is too few
# expect: of the Rayleigh time
# expect: (limits: <= 0.5 Rayleigh time, >= 5 steps per contact); raise dem.substeps to at least 55
# The default pellets (1.75 mm, E = 1e7 Pa: Rayleigh time 5.87e-5 s; the wall contact at
# dem.max_impact_speed 5 m/s lasts 9.2e-5 s) with a DEM step of 1e-3 / 2 = 5e-4 s: 8.5
# Rayleigh times and 0.18 steps per contact. dem-node refuses it at step 0 with the same
# words (dem::check_time_step); wurster check and wurster run refuse it before anything
# starts.
dem:
  substeps: 2
