camera: { position: [0, 2, -8], look_at: [0, 1, 0] }
objects:
  - sphere: { radius: 1, radius: 2 }
