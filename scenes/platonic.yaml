# The five regular solids under an orthographic camera, each rotated about an
# axis of its own, with a mirror floor.
image: { width: 640, height: 320, samples: 4 }
background: [0.9, 0.92, 0.95]
camera:
  projection: orthographic
  view_height: 5
  position: [0, 4, -10]
  look_at: [0, 0.9, 0]
lights:
  - directional: { direction: [0.5, -1, 0.8], color: 0.9 }
  - point: { position: [-6, 5, -6], diffuse: 0.3, specular: 0.5 }
materials:
  solid: { color: [0.85, 0.45, 0.2], specular: 0.7, shininess: 100 }
objects:
  - plane: { equation: [0, 1, 0, 0] }
    material: { color: 0.3, reflective: 0.5, specular: 0.2, shininess: 50 }
  - group:
      - polyhedron: { regular: tetrahedron }
        transform: [{ rotate: { axis: [1, 1, 0], angle: 30 } }, { translate: [-4, 1, 0] }]
      - polyhedron: { regular: cube }
        transform: [{ rotate: [20, 35, 0] }, { translate: [-2, 1, 0] }]
      - polyhedron: { regular: octahedron }
        transform: [{ rotate: [0, 30, 15] }, { translate: [0, 1, 0] }]
      - polyhedron: { regular: dodecahedron }
        transform: [{ rotate: [10, 20, 30] }, { translate: [2, 1, 0] }]
      - polyhedron: { regular: icosahedron }
        transform: [{ rotate: { axis: [0, 1, 1], angle: 40 } }, { translate: [4, 1, 0] }]
    material: solid
