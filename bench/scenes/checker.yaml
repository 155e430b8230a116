# The POV-Ray twin of the patterns both renderers define alike: a checkered
# floor to the horizon, gradient-coloured spheres and a checkered box. Textures
# are read at the point (`filter_textures: false`), as POV-Ray reads them, so
# that the two pictures can be compared pixel by pixel.
image: { width: 960, height: 540, filter_textures: false }
camera: { position: [0, 2.2, -7], look_at: [0, 0.8, 0], fov: 45 }
background: [0.2, 0.3, 0.5]
lights:
  - point: { position: [-6, 9, -8], color: 0.8 }
  - point: { position: [7, 5, -3], color: 0.4 }
materials:
  floor:
    color: { checker: [[0.9, 0.9, 0.85], [0.15, 0.2, 0.3]] }
    diffuse: 0.8
    specular: 0
  sky-blue:
    color: { gradient: [0, 1, 0], map: [[0, [1, 1, 1]], [0.5, [0.2, 0.4, 0.9]], [1, [0.05, 0.05, 0.3]]] }
    specular: 0.6
    shininess: 60
  sunset:
    color: { gradient: [1, 0, 0], map: [[0, [0.9, 0.2, 0.1]], [1, [1, 0.9, 0.2]]], transform: [{ scale: 0.5 }] }
    specular: 0.6
    shininess: 60
  dice:
    color: { checker: [[0.8, 0.1, 0.1], [0.95, 0.95, 0.95]], transform: [{ scale: 0.25 }] }
    reflective: 0.2
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: floor
  - sphere: { center: [0, 0, 0], radius: 1 }
    transform: [{ translate: [-2.2, 1, 0.5] }]
    material: sky-blue
  - sphere: { center: [0, 0, 0], radius: 1 }
    transform: [{ translate: [2.2, 1, 0.5] }]
    material: sunset
  - box: { min: [-0.75, 0, -0.75], max: [0.75, 1.5, 0.75] }
    transform: [{ rotate: [0, 30, 0] }, { translate: [0, 0, 1.8] }]
    material: dice
