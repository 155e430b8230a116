camera: { position: [1, 1, 1], look_at: [1, 1, 1] }
objects: []
