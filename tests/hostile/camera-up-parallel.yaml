camera: { position: [0, 0, 0], look_at: [0, 3, 0] }
objects: []
