# A checkered floor to the horizon at one sample per pixel: the test of
# texture filtering (docs/images/horizon-*.png show it with
# `filter_textures: false` and with the default, true).
image: { width: 640, height: 240, samples: 1 }
camera: { position: [0, 1, 0], look_at: [0, 0.75, 10], fov: 35 }
background: [0.5, 0.65, 0.85]
ambient: 1
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: { color: { checker: [0.9, 0.1], transform: [{ scale: 0.5 }] }, ambient: 1, diffuse: 0, specular: 0 }
