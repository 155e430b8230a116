camera: { position: [0, 2, -8], look_at: [0, 1, 0] }
objects:
  - box: { min: [1, 1, 1], max: [0, 0, 0] }
