camera: { position: [0, 0, 0], look_at: [0, 0, 1], fov: 0 }
objects: []
