# expect: run.output.particle_velocity: expected true or false, got 'sometimes'
run:
  output:
    particle_velocity: sometimes
