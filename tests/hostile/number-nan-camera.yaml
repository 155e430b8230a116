camera: { position: [0, 0, -.nan], look_at: [0, 0, 0] }
objects: []
