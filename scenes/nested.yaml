# Nested groups: a table whose legs, top and the things on it are placed in the
# table's own space, then the whole table is turned and moved. Materials set on
# a group are inherited by everything inside that does not set its own.
image: { width: 640, height: 480, samples: 4 }
background: [0.6, 0.7, 0.85]
ambient: 0.8
camera:
  position: [4.5, 4, -6]
  look_at: [0, 1, 0]
  fov: 45
lights:
  - point: { position: [-4, 9, -5], color: 0.9 }
  - directional: { direction: [1, -2, 1], diffuse: 0.25, specular: 0 }
materials:
  wood:   { color: "#8b5a2b", specular: 0.2, shininess: 30 }
  marble: { color: [0.9, 0.9, 0.88], specular: 0.6, shininess: 150, reflective: 0.15 }
  chrome: { color: 0.2, diffuse: 0.2, specular: 1, shininess: 500, reflective: 0.7 }
objects:
  - plane: { normal: [0, 1, 0] }
    material: { color: [0.35, 0.4, 0.35], specular: 0.05, shininess: 10 }
  - name: table
    material: wood
    transform: [{ rotate: [0, 25, 0] }, { translate: [0, 0, 0.5] }]
    group:
      - name: top
        box: { min: [-1.5, 1.0, -1.0], max: [1.5, 1.12, 1.0] }
        material: marble
      - name: legs          # four legs in the table's space, all wood (inherited)
        group:
          - box: { min: [-1.4, 0, -0.9], max: [-1.25, 1, -0.75] }
          - box: { min: [1.25, 0, -0.9], max: [1.4, 1, -0.75] }
          - box: { min: [-1.4, 0, 0.75], max: [-1.25, 1, 0.9] }
          - box: { min: [1.25, 0, 0.75], max: [1.4, 1, 0.9] }
      - name: things on the table
        transform: [{ translate: [0, 1.12, 0] }]
        material: chrome
        group:
          - sphere: { center: [-0.8, 0.35, 0.2], radius: 0.35 }
          - ellipsoid: { center: [0.2, 0.2, -0.3], radii: [0.4, 0.2, 0.25] }
            material: { color: [0.9, 0.3, 0.1], shininess: 60 }
          - polyhedron: { regular: icosahedron }
            material: { color: [0.2, 0.4, 0.9], shininess: 90 }
            transform: [{ scale: 0.3 }, { rotate: [20, 10, 0] }, { translate: [0.9, 0.3, 0.4] }]
