# Rolling hills from a 64 x 64 16-bit picture (terrain.png, written by
# make_heights.py), stretched over a 6 x 6 square, with a lake as a plane.
image: { width: 160, height: 100 }
background: [0.65, 0.75, 0.9]
camera: { position: [0, 4.5, -6.5], look_at: [0, 0.3, 0], fov: 45 }
lights:
  - directional: { direction: [0.4, -1, 0.6], color: 0.85 }
  - point: { position: [-6, 5, -6], diffuse: 0.25, specular: 0 }
objects:
  - heightfield: { file: terrain.png }
    transform: [{ translate: [-0.5, 0, -0.5] }, { scale: [6, 1.6, 6] }]
    material: { color: [0.45, 0.62, 0.3], specular: 0.1, shininess: 10 }
  - plane: { normal: [0, 1, 0], point: [0, 0.75, 0] }
    material: { color: [0.2, 0.35, 0.55], reflective: 0.3, specular: 0.6, shininess: 80 }
