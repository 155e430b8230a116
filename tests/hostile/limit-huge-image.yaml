camera: { position: [0, 2, -8], look_at: [0, 1, 0] }
image: { width: 65536, height: 65536 }
objects: []
