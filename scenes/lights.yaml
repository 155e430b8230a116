# Light and lens: a room lit by an area light in the ceiling and a spot on
# the back wall, a glass of water-tinted glass that absorbs red, a faint fog,
# and a lens focused on the glass.
image:
  width: 640
  height: 400
  samples: 32
  max_depth: 6
  adaptive: { threshold: 0.02, min: 8 }
background: [0.02, 0.02, 0.03]
ambient: 0.1
fog: { color: [0.55, 0.58, 0.65], distance: 70 }
camera:
  position: [0, 2.1, -6.5]
  look_at: [0.4, 1.0, 0]
  fov: 48
  aperture: 0.18
  focal_distance: 6.6
lights:
  - area: { position: [0, 4.9, 0.5], u: [1.6, 0, 0], v: [0, 0, 1.6], samples: [4, 4], color: 0.75,
            fade: { distance: 5, power: 2 } }
  - spot: { position: [-2.8, 4.2, -2], look_at: [-1.6, 0, 2.2], radius: 12, falloff: 20,
            tightness: 2, color: [1.0, 0.85, 0.6] }
materials:
  wall:   { color: [0.8, 0.78, 0.72], diffuse: 0.8, specular: 0.05, shininess: 10 }
  floor:  { color: { checker: [[0.75, 0.72, 0.66], [0.3, 0.28, 0.26]], transform: [{ scale: 0.8 }] },
            diffuse: 0.8, specular: 0.2, shininess: 40, reflective: 0.08 }
  glass:  { color: [1, 1, 1], ambient: 0, diffuse: 0, specular: 0.9, shininess: 300,
            reflective: 0.08, transparency: 0.95, ior: 1.5, fresnel: true,
            absorption: [1.6, 0.5, 0.15] }
  red:    { color: [0.75, 0.12, 0.08], specular: 0.5, shininess: 60 }
  gold:   { color: "#d4a017", specular: 0.8, shininess: 120, reflective: 0.2 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: floor
  - plane: { normal: [0, -1, 0], point: [0, 5, 0] }
    material: wall
  - plane: { normal: [0, 0, -1], point: [0, 0, 4] }
    material: wall
  - plane: { normal: [1, 0, 0], point: [-4, 0, 0] }
    material: wall
  - plane: { normal: [-1, 0, 0], point: [4, 0, 0] }
    material: wall
  - difference:
      - cylinder: { base: [0, 0, 0], apex: [0, 1.6, 0], radius: 0.6 }
      - cylinder: { base: [0, 0.15, 0], apex: [0, 1.7, 0], radius: 0.5 }
    material: glass
    transform: [{ translate: [0.5, 0, 0.3] }]
  - sphere: { center: [-1.6, 0.7, 2.2], radius: 0.7 }
    material: red
  - torus: { major_radius: 0.55, minor_radius: 0.18 }
    material: gold
    transform: [{ rotate: [70, 0, 0] }, { translate: [2.0, 0.75, 1.2] }]
  - box: { min: [-0.4, 0, -0.4], max: [0.4, 0.8, 0.4] }
    material: red
    transform: [{ rotate: [0, 25, 0] }, { translate: [-1.2, 0, -2.2] }]
