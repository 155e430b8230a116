camera: { position: [0, 2, -8], look_at: [0, 1, 0] }
define:
  a: { instance: b }
  b: { instance: c }
  c: { instance: a }
objects:
  - instance: a
