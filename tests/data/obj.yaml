# An OBJ cube with its MTL material, beside a smooth octahedron whose normals
# come from its file, on a floor.
image: { width: 64, height: 48 }
camera: { position: [0.5, 2.5, -4.5], look_at: [0.5, 0.4, 0], fov: 50 }
lights:
  - point: { position: [-3, 5, -4] }
  - point: { position: [4, 3, -2], color: 0.4 }
objects:
  - plane: { normal: [0, 1, 0] }
    material: { color: 0.7, specular: 0.1, shininess: 10 }
  - mesh: { file: cube.obj }
    transform: [{ rotate: [0, 25, 0] }, { translate: [-1.2, 0, 0] }]
  - mesh: { file: octahedron.obj }
    material: { color: [0.3, 0.5, 0.9], shininess: 60 }
    transform: [{ scale: 0.8 }, { translate: [1.4, 0.8, 0] }]
