# Constructive solid geometry: a die (a rounded cube minus its pips), a glass
# lens (the intersection of two spheres), a pipe (a cylinder minus a thinner
# one, cut open by a half-space) and a chain of tori.
image: { width: 800, height: 400, samples: 4, max_depth: 10 }
background: [0.75, 0.82, 0.9]
camera: { position: [0, 4.2, -9], look_at: [0, 0.9, 0], fov: 38 }
lights:
  - point: { position: [-6, 9, -7], color: 0.8 }
  - point: { position: [7, 5, -5], diffuse: 0.35, specular: 0.4 }
materials:
  ivory: { color: [0.95, 0.92, 0.85], specular: 0.5, shininess: 60 }
  pips: { color: [0.1, 0.1, 0.12], specular: 0.3, shininess: 40 }
  glass: { color: [0.95, 1, 0.97], ambient: 0, diffuse: 0, specular: 0.8, shininess: 200, reflective: 1, transparency: 1, ior: 1.5, fresnel: true }
  copper: { color: [0.85, 0.45, 0.3], specular: 0.8, shininess: 120, reflective: 0.2 }
  steel: { color: [0.6, 0.62, 0.66], specular: 0.9, shininess: 150, reflective: 0.35 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: { color: [0.55, 0.55, 0.52], reflective: 0.15, specular: 0.1 }
  # The die: a cube with rounded edges (a box cut by a sphere) minus six
  # dimples, which keep their own dark material.
  - difference:
      - intersection:
          - box: { min: [-1, -1, -1], max: [1, 1, 1] }
          - sphere: { radius: 1.6 }
      - group:
          - sphere: { center: [0, 1.1, 0], radius: 0.2 }
          - sphere: { center: [-0.45, -0.45, -1.1], radius: 0.2 }
          - sphere: { center: [0.45, 0.45, -1.1], radius: 0.2 }
          - sphere: { center: [1.1, -0.45, -0.45], radius: 0.2 }
          - sphere: { center: [1.1, 0, 0], radius: 0.2 }
          - sphere: { center: [1.1, 0.45, 0.45], radius: 0.2 }
        material: pips
    material: ivory
    transform: [{ scale: 0.8 }, { rotate: [0, -25, 0] }, { translate: [-3, 0.8, 0] }]
  # A biconvex lens standing on its rim.
  - intersection:
      - sphere: { center: [0, 0, -1.6], radius: 1.9 }
      - sphere: { center: [0, 0, 1.6], radius: 1.9 }
    material: glass
    transform: [{ rotate: [0, 20, 0] }, { translate: [-0.6, 1.05, -0.6] }]
  # A pipe: a tube, cut along its length to show its wall.
  - difference:
      - cylinder: { base: [0, 0, -1.3], apex: [0, 0, 1.3], radius: 0.7 }
      - cylinder: { base: [0, 0, -1.4], apex: [0, 0, 1.4], radius: 0.5 }
      - plane: { normal: [0, -1, 0], point: [0, 0.25, 0] }
    material: copper
    transform: [{ rotate: [0, 35, 0] }, { translate: [1.6, 0.7, 0] }]
  # A chain of tori, every other link turned upright, hanging over the rest.
  - group:
      - torus: { major_radius: 0.5, minor_radius: 0.1 }
        transform: [{ translate: [-2.0, 0, 0] }]
      - torus: { major_radius: 0.5, minor_radius: 0.1 }
        transform: [{ rotate: [90, 0, 0] }, { translate: [-1.2, 0, 0] }]
      - torus: { major_radius: 0.5, minor_radius: 0.1 }
        transform: [{ translate: [-0.4, 0, 0] }]
      - torus: { major_radius: 0.5, minor_radius: 0.1 }
        transform: [{ rotate: [90, 0, 0] }, { translate: [0.4, 0, 0] }]
      - torus: { major_radius: 0.5, minor_radius: 0.1 }
        transform: [{ translate: [1.2, 0, 0] }]
      - torus: { major_radius: 0.5, minor_radius: 0.1 }
        transform: [{ rotate: [90, 0, 0] }, { translate: [2.0, 0, 0] }]
    material: steel
    transform: [{ rotate: [0, 0, 8] }, { translate: [0, 2.6, 1.5] }]
