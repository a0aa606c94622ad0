# expect: vec3-length.yaml:3: gravity
# expect: expected a list of 3 numbers, got 2 values
gravity: [0.0, -9.81]
