camera: { position: [0, 2, -8], look_at: [0, 1, 0] }
image: { width: 10.5 }
objects: []
