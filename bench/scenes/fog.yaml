# The POV-Ray twin of constant fog: a checkered floor receding to the horizon,
# shapes from 5 to 50 units away, a mirror sphere (its reflected rays are
# fogged along their own length) and a glass sphere (no fog inside it; white,
# as strahl tints the light through a clear object by its colour and POV-Ray
# does not), under fog of distance 18. Textures are read at the point
# (`filter_textures: false`), as POV-Ray reads them. Compared pixel by pixel
# with POV-Ray's `fog { fog_type 1 }` (bench/run.py --scenes fog).
image: { width: 640, height: 480, filter_textures: false }
camera: { position: [0, 1.8, -8], look_at: [0, 1.2, 4], fov: 45 }
background: [0.1, 0.15, 0.35]
fog: { color: [0.3, 0.34, 0.42], distance: 18 }
lights:
  - point: { position: [-8, 12, -10], color: 0.9 }
  - point: { position: [10, 6, -2], color: 0.3 }
materials:
  floor:
    color: { checker: [[0.85, 0.85, 0.8], [0.2, 0.25, 0.3]], transform: [{ scale: 2 }] }
    diffuse: 0.8
    specular: 0
  red:    { color: [0.8, 0.15, 0.1], specular: 0.6, shininess: 80 }
  teal:   { color: [0.1, 0.55, 0.5], specular: 0.5, shininess: 60 }
  gold:   { color: "#d4a017", specular: 0.8, shininess: 120 }
  mirror: { color: [0.1, 0.1, 0.1], diffuse: 0.1, specular: 0.9, shininess: 400, reflective: 0.85 }
  glass:  { color: 1, ambient: 0, diffuse: 0, specular: 0.9, shininess: 300,
            reflective: 0.1, transparency: 1, ior: 1.5 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: floor
  - sphere: { center: [-1.2, 1, 0], radius: 1 }
    material: mirror
  - sphere: { center: [1.3, 0.6, -2.5], radius: 0.6 }
    material: glass
  - sphere: { center: [2.4, 1, 3], radius: 1 }
    material: red
  - sphere: { center: [-3.5, 1.2, 8], radius: 1.2 }
    material: teal
  - sphere: { center: [3.5, 1.5, 16], radius: 1.5 }
    material: gold
  - sphere: { center: [-6, 2, 28], radius: 2 }
    material: red
  - box: { min: [-2, 0, -2], max: [2, 6, 2] }
    material: teal
    transform: [{ rotate: [0, 25, 0] }, { translate: [6, 0, 42] }]
