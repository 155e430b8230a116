# Instancing: one "molecule" is defined once and placed many times, each copy
# with its own transform and, where its parts set none, its own material. The
# geometry is stored once however many instances there are.
image: { width: 640, height: 480, samples: 4 }
background: [0.02, 0.02, 0.04]
camera:
  position: [0, 6, -11]
  look_at: [0, 0.5, 0]
  fov: 45
lights:
  - point: { position: [-6, 10, -8] }
  - point: { position: [8, 4, -2], diffuse: [0.3, 0.3, 0.4], specular: 0.3 }
materials:
  carbon: { color: 0.15, specular: 0.6, shininess: 80 }
  red:    { color: [0.85, 0.2, 0.15] }
  green:  { color: [0.2, 0.75, 0.3] }
  blue:   { color: [0.2, 0.35, 0.9] }
define:
  molecule:
    group:
      - sphere: { radius: 0.45 }          # no material: takes the instance's
      - sphere: { center: [0.6, 0.3, 0], radius: 0.25 }
        material: carbon
      - sphere: { center: [-0.6, 0.3, 0], radius: 0.25 }
        material: carbon
      - sphere: { center: [0, -0.35, 0.55], radius: 0.25 }
        material: carbon
  row:                                     # defines can instance other defines
    group:
      - instance: molecule
        transform: [{ translate: [-3, 0, 0] }]
      - instance: molecule
        transform: [{ rotate: [0, 60, 0] }, { translate: [-1, 0, 0] }]
      - instance: molecule
        transform: [{ rotate: [0, 120, 0] }, { translate: [1, 0, 0] }]
      - instance: molecule
        transform: [{ rotate: [0, 180, 0] }, { translate: [3, 0, 0] }]
objects:
  - plane: { normal: [0, 1, 0], point: [0, -0.7, 0] }
    material: { color: 0.6, specular: 0.3, shininess: 40, reflective: 0.3 }
  - instance: row
    material: red
    transform: [{ translate: [0, 0, -1.5] }]
  - instance: row
    material: green
    transform: [{ translate: [0, 0, 0.5] }]
  - instance: row
    material: blue
    transform: [{ scale: 0.8 }, { translate: [0, 0.2, 2.5] }]
