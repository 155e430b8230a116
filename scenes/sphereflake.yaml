# A sphereflake built by recursive instancing: every level is a sphere with
# nine smaller copies of the level below around it. Four levels draw
# 1 + 9 + 81 + 729 + 6561 = 7381 spheres from five stored ones.
image: { width: 640, height: 480, samples: 1, max_depth: 3 }
background: [0.1, 0.1, 0.15]
camera:
  position: [2.6, 2.0, -3.0]
  look_at: [0, 0.1, 0]
  fov: 50
lights:
  - point: { position: [-4, 6, -4] }
  - point: { position: [4, 3, -5], diffuse: 0.3, specular: 0.3 }
materials:
  flake: { color: [0.8, 0.75, 0.7], specular: 0.8, shininess: 120, reflective: 0.35 }
define:
  level0: { sphere: {} }
  level1:
    group:
      - sphere: {}
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 0, 0] }] }
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 120, 0] }] }
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 240, 0] }] }
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 60, 0] }] }
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 180, 0] }] }
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 300, 0] }] }
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 0, 0] }] }
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 120, 0] }] }
      - { instance: level0, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 240, 0] }] }
  level2:
    group:
      - sphere: {}
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 0, 0] }] }
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 120, 0] }] }
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 240, 0] }] }
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 60, 0] }] }
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 180, 0] }] }
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 300, 0] }] }
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 0, 0] }] }
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 120, 0] }] }
      - { instance: level1, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 240, 0] }] }
  level3:
    group:
      - sphere: {}
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 0, 0] }] }
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 120, 0] }] }
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 240, 0] }] }
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 60, 0] }] }
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 180, 0] }] }
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 300, 0] }] }
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 0, 0] }] }
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 120, 0] }] }
      - { instance: level2, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 240, 0] }] }
  level4:
    group:
      - sphere: {}
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 0, 0] }] }
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 120, 0] }] }
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 0] }, { rotate: [0, 240, 0] }] }
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 60, 0] }] }
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 180, 0] }] }
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, 45] }, { rotate: [0, 300, 0] }] }
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 0, 0] }] }
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 120, 0] }] }
      - { instance: level3, transform: [{ scale: 0.333 }, { translate: [1.333, 0, 0] }, { rotate: [0, 0, -30] }, { rotate: [0, 240, 0] }] }
objects:
  - plane: { normal: [0, 1, 0], point: [0, -1, 0] }
    material: { color: [0.5, 0.5, 0.55], specular: 0.1, shininess: 20 }
  - instance: level4
    material: flake
