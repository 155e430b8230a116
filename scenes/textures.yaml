# Patterns and textures: a checkered floor to the horizon, a marble sphere,
# a wooden box, a textured glTF crate (colour and normal map,
# scenes/models/crate.gltf), a bump-mapped sphere and a globe of gradients.
image: { width: 960, height: 540, samples: 4 }
camera: { position: [0.4, 2.1, -7.2], look_at: [0, 0.9, 0], fov: 42 }
background: [0.45, 0.6, 0.8]
ambient: 0.6
lights:
  - point: { position: [-6, 9, -7], color: 0.8 }
  - point: { position: [8, 6, -4], color: 0.35 }
materials:
  floor:
    color: { checker: [[0.85, 0.85, 0.8], [0.12, 0.14, 0.2]] }
    diffuse: 0.8
    specular: 0.2
    reflective: 0.08
  marble:
    color:
      marble: { map: [[0, [0.95, 0.94, 0.9]], [0.7, [0.8, 0.78, 0.75]], [1, [0.25, 0.2, 0.22]]] }
      turbulence: 0.6
      transform: [{ scale: 0.45 }, { rotate: [0, 0, 30] }]
    specular: 0.7
    shininess: 120
    reflective: 0.05
  wood:
    color:
      wood: { map: [[0, [0.75, 0.5, 0.28]], [0.8, [0.55, 0.33, 0.16]], [1, [0.35, 0.2, 0.09]]] }
      turbulence: 0.08
      transform: [{ scale: 0.12 }, { rotate: [90, 0, 0] }, { translate: [0.3, 0, -2] }]
    specular: 0.3
    shininess: 40
  hammered:
    color: [0.8, 0.42, 0.2]
    diffuse: 0.7
    specular: 0.9
    shininess: 150
    reflective: 0.15
    bump: { amount: 0.25, pattern: { granite: {}, transform: [{ scale: 1.5 }] } }
  bands:
    color:
      gradient: [0, 1, 0]
      map: [[0, [0.1, 0.3, 0.7]], [0.5, [0.95, 0.95, 1]], [1, [0.1, 0.3, 0.7]]]
      turbulence: 0.1
      transform: [{ scale: 0.3 }]
    specular: 0.5
    shininess: 80
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: floor
  - sphere: { center: [0, 0, 0], radius: 0.9 }
    transform: [{ translate: [-2.3, 0.9, 0.4] }]
    material: marble
  - box: { min: [-0.7, 0, -0.5], max: [0.7, 1.0, 0.5] }
    transform: [{ rotate: [0, -20, 0] }, { translate: [0.1, 0, 1.3] }]
    material: wood
  - import: { file: models/crate.gltf }
    transform: [{ scale: 1.1 }, { rotate: [0, 35, 0] }, { translate: [2.4, 0.55, 0.6] }]
  - sphere: { center: [0, 0, 0], radius: 0.6 }
    transform: [{ translate: [-0.6, 0.6, -1.2] }]
    material: hammered
  - sphere: { center: [0, 0, 0], radius: 0.45 }
    transform: [{ translate: [1.15, 0.45, -1.6] }]
    material: bands
