run: &r {name: "flow \u00e9", end_time: 1.0e-2, coupling_dt: !!float 1e-3}
grid: {lower: [-0.05, -0.05, 0], upper: [0.05, 0.05, 0.1], cells: [2, 2, 4]}
dem: {particle: {diameter: 1.75e-3, density: 1500}, substeps: 0x10}
extra: *r
