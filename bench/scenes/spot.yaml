# The POV-Ray twin of spot lights: three spots of different cones (a hard-
# edged one, a wide soft one with a high tightness, one that fades with
# distance) over a floor, three spheres and a box, and a dim point light low
# in front so that nothing outside the cones is black. Compared pixel by pixel
# with POV-Ray's `spotlight` (bench/run.py --scenes spot).
image: { width: 640, height: 480 }
camera: { position: [0, 3.2, -9], look_at: [0, 0.8, 0.5], fov: 45 }
background: [0.05, 0.06, 0.09]
ambient: 0.3
lights:
  # Warm and nearly hard-edged, on the red sphere.
  - spot: { position: [-4, 7, -3], look_at: [-2, 0, 0.5], radius: 12, falloff: 16, color: [1, 0.9, 0.7] }
  # Cool and wide, its soft edge narrowed further by the tightness.
  - spot: { position: [6, 5, -5], look_at: [1.5, 0, 1], radius: 5, falloff: 30, tightness: 10, color: [0.45, 0.65, 1] }
  # From high behind, fading with distance: full at 5 units, 0.4 of it at 10.
  - spot: { position: [0.5, 8, 4], look_at: [0, 0, 1], radius: 18, falloff: 32, tightness: 2, color: 1,
            fade: { distance: 5, power: 2 } }
  - point: { position: [1, 1.5, -9], color: 0.12 }
materials:
  floor: { color: [0.8, 0.8, 0.75], diffuse: 0.8, specular: 0 }
  red:   { color: [0.8, 0.15, 0.1], specular: 0.6, shininess: 80 }
  teal:  { color: [0.1, 0.55, 0.5], specular: 0.5, shininess: 60 }
  gold:  { color: "#d4a017", specular: 0.8, shininess: 120 }
  white: { color: [0.9, 0.9, 0.9], diffuse: 0.8, specular: 0.3, shininess: 40 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: floor
  - sphere: { center: [-2, 1, 0.5], radius: 1 }
    material: red
  - sphere: { center: [2, 0.8, 1], radius: 0.8 }
    material: teal
  - sphere: { center: [0.4, 0.5, -1.6], radius: 0.5 }
    material: gold
  - box: { min: [-0.7, 0, -0.7], max: [0.7, 1.4, 0.7] }
    material: white
    transform: [{ rotate: [0, 30, 0] }, { translate: [0.2, 0, 2.6] }]
