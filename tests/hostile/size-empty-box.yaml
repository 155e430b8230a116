camera: { position: [0, 2, -8], look_at: [0, 1, 0] }
objects:
  - box: { min: [0, 0, 0], max: [1, 0, 1] }
