# Soft shadows: a sphere and a box under a square area light of 4 x 4 cells,
# at 1 sample per pixel. docs/scene-format.md shows it beside a 2 x 2 light
# at 16 samples per pixel (samples: [2, 2] and --samples 16).
image: { width: 480, height: 320, samples: 1 }
background: [0.05, 0.05, 0.07]
ambient: 0.1
camera: { position: [0, 3.2, -6], look_at: [0, 0.6, 0], fov: 45 }
lights:
  - area: { position: [-1.5, 5, -1], u: [2, 0, 0], v: [0, 0, 2], samples: [4, 4] }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: { color: [0.8, 0.78, 0.74], specular: 0.1, shininess: 10 }
  - sphere: { center: [-0.4, 1, 0.4], radius: 0.9 }
    material: { color: [0.75, 0.2, 0.12], specular: 0.6, shininess: 60 }
  - box: { min: [1.2, 0, -1.2], max: [2, 1.5, -0.4] }
    material: { color: [0.2, 0.4, 0.7] }
