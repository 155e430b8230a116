# The same cube from an ASCII and a binary PLY file, one flat and one with
# normals computed for smooth shading.
image: { width: 64, height: 48 }
camera: { position: [0.5, 2.5, -4.5], look_at: [0.5, 0.4, 0], fov: 50 }
lights: [ { point: { position: [-3, 5, -4] } } ]
objects:
  - plane: { normal: [0, 1, 0] }
    material: { color: 0.7, specular: 0.1, shininess: 10 }
  - mesh: { file: cube_ascii.ply }
    material: { color: [0.9, 0.6, 0.2] }
    transform: [{ rotate: [0, 30, 0] }, { translate: [-1.2, 0, 0] }]
  - mesh: { file: cube_binary.ply, smooth: true }
    material: { color: [0.2, 0.7, 0.5] }
    transform: [{ rotate: [0, -20, 0] }, { translate: [1.0, 0, 0] }]
