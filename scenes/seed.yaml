# The seed scene: the five shapes of the paper (plane, polyhedron, sphere,
# ellipsoid, box), two lights, shadows, a mirror and a glass sphere.
image:
  width: 640
  height: 480
  samples: 4
  max_depth: 5
background: [0.05, 0.06, 0.09]
ambient: [1, 1, 1]
camera:
  position: [0, 2.4, -8]
  look_at: [0, 0.9, 0]
  fov: 50
lights:
  - point: { position: [-5, 8, -6], color: [1, 1, 1] }
  - point: { position: [6, 6, -3], color: [0.35, 0.35, 0.42] }
materials:
  floor:  { color: [0.75, 0.75, 0.7], diffuse: 0.8, specular: 0.1, shininess: 20 }
  red:    { color: [0.8, 0.15, 0.1], specular: 0.6, shininess: 80 }
  gold:   { color: "#d4a017", specular: 0.8, shininess: 120 }
  teal:   { color: [0.1, 0.55, 0.5], specular: 0.5, shininess: 60 }
  mirror: { color: [0.1, 0.1, 0.1], diffuse: 0.1, specular: 0.9, shininess: 400, reflective: 0.85 }
  glass:  { color: [0.95, 0.97, 1.0], ambient: 0, diffuse: 0, specular: 0.9, shininess: 300,
            reflective: 0.1, transparency: 1, ior: 1.5 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: floor
  - sphere: { center: [-2.2, 1, 0.5], radius: 1 }
    material: red
  - ellipsoid: { center: [2.3, 0.6, 0.8], radii: [0.9, 0.6, 0.6] }
    material: teal
    transform: [{ rotate: [0, 30, 0] }]
  - box: { min: [-0.7, 0, -0.7], max: [0.7, 1.4, 0.7] }
    material: mirror
    transform: [{ rotate: [0, 35, 0] }, { translate: [0, 0, 2.2] }]
  - polyhedron: { regular: dodecahedron }
    material: gold
    transform: [{ scale: 0.8 }, { translate: [0.2, 0.65, -1.2] }]
  - polyhedron: { regular: octahedron }
    material: red
    transform: [{ scale: 0.6 }, { rotate: [0, 20, 0] }, { translate: [-0.9, 0.6, -2.6] }]
  - sphere: { center: [1.4, 0.7, -2.4], radius: 0.7 }
    material: glass
