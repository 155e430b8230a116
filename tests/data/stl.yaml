# The cube from an ASCII and a binary STL file.
image: { width: 64, height: 48 }
camera: { position: [0.5, 2.5, -4.5], look_at: [0.5, 0.4, 0], fov: 50 }
lights: [ { point: { position: [-3, 5, -4] } } ]
objects:
  - plane: { normal: [0, 1, 0] }
    material: { color: 0.7, specular: 0.1, shininess: 10 }
  - mesh: { file: cube_ascii.stl }
    material: { color: [0.8, 0.2, 0.6] }
    transform: [{ rotate: [0, 40, 0] }, { translate: [-1.2, 0, 0] }]
  - mesh: { file: cube_binary.stl }
    material: { color: [0.6, 0.6, 0.9], reflective: 0.3 }
    transform: [{ rotate: [0, -15, 0] }, { translate: [1.0, 0, 0] }]
