# A glTF scene seen through its own camera and lit by its own light, with the
# binary version of the same file placed again, smaller, in its own material.
image: { width: 64, height: 48 }
background: [0.5, 0.6, 0.8]
camera: { file: cubes.gltf }
lights:
  - import: { file: cubes.gltf }
  - directional: { direction: [1, -2, -1], color: 0.3 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, -0.01, 0] }
    material: { color: 0.6, specular: 0.1, shininess: 10 }
  - import: { file: cubes.gltf }
  - import: { file: cubes.glb }
    material: { color: [0.2, 0.5, 0.9] }
    transform: [{ scale: 0.5 }, { translate: [-0.5, 0, 1.8] }]
