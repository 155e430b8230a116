# Pictures on surfaces, for bench/texture_cost.py: a checkered floor, three
# textured glTF crates (colour and normal maps), and a sphere, a box and a
# torus wearing a picture by each mapping.
image: { width: 960, height: 540, samples: 4 }
camera: { position: [0.4, 2.1, -7.2], look_at: [0, 0.9, 0], fov: 42 }
background: [0.45, 0.6, 0.8]
ambient: 0.6
lights:
  - point: { position: [-6, 9, -7], color: 0.8 }
  - point: { position: [8, 6, -4], color: 0.35 }
materials:
  floor: { color: { checker: [[0.85, 0.85, 0.8], [0.12, 0.14, 0.2]] }, diffuse: 0.8, specular: 0.2, reflective: 0.08 }
  globe: { color: { image: { file: ../../scenes/models/crate.png, mapping: spherical } }, specular: 0.5, shininess: 80 }
  poster: { color: { image: { file: ../../scenes/models/crate.png } }, specular: 0.1 }
  ring: { color: { image: { file: ../../scenes/models/crate.png, mapping: uv } }, specular: 0.4, shininess: 60 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: floor
  - import: { file: ../../scenes/models/crate.gltf }
    transform: [{ rotate: [0, 35, 0] }, { translate: [2.4, 0.5, 0.6] }]
  - import: { file: ../../scenes/models/crate.gltf }
    transform: [{ rotate: [0, -10, 0] }, { translate: [1.2, 0.5, 2.2] }]
  - import: { file: ../../scenes/models/crate.gltf }
    transform: [{ scale: 0.6 }, { rotate: [0, 60, 0] }, { translate: [2.2, 1.3, 0.8] }]
  - sphere: { center: [0, 0, 0], radius: 0.9 }
    transform: [{ translate: [-2.3, 0.9, 0.4] }]
    material: globe
  - box: { min: [0, 0, 0], max: [1, 1, 0.2] }
    transform: [{ scale: 1.4 }, { translate: [-0.7, 0, 1.5] }]
    material: poster
  - torus: { major_radius: 0.5, minor_radius: 0.18 }
    transform: [{ rotate: [60, 0, 20] }, { translate: [-0.5, 0.6, -1.0] }]
    material: ring
