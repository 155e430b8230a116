# A picture whose header claims ten billion pixels: refused before decoding.
camera: { position: [0, 0, -5], look_at: [0, 0, 0] }
objects:
  - sphere: { center: [0, 0, 0], radius: 1 }
    material: { color: { image: { file: texture-huge.png } } }
