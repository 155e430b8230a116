camera: { position: [0, 2, -8], look_at: [0, 1, 0] }
objects: []
lights: [ { spotlight: { position: [0, 1, 0] } } ]
