# A bouncing ball: two seconds at 24 frames a second. The ball falls with
# smooth keys, squashes on each landing (step keys), and the camera turns
# slowly around the scene on an axis-angle key.
#   strahl render scenes/bounce.yaml -o bounce.####.png
#   ffmpeg -framerate 24 -i bounce.%04d.png -c:v libx264 -pix_fmt yuv420p bounce.mp4
animation: { frames: 48, fps: 24 }
image: { width: 480, height: 270, samples: 4 }
background: [0.55, 0.7, 0.9]
ambient: 0.15
camera:
  position: { keys: [[0, [0, 1.6, -6]], [2, [2.4, 1.9, -5.5]]], interpolation: smooth }
  look_at: [0, 0.8, 0]
  fov: 40
lights:
  - point: { position: [-4, 6, -5], color: 0.9 }
materials:
  floor: { color: { checker: [[0.85, 0.85, 0.8], [0.25, 0.3, 0.35]] }, diffuse: 0.8,
           reflective: 0.1 }
  ball:  { color: { keys: [[0, "#e0402a"], [1, "#e0b02a"], [2, "#e0402a"]] },
           specular: 0.6, shininess: 80 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: floor
  - sphere: { center: [0, 0, 0], radius: 0.5 }
    material: ball
    transform:
      # Squash on landing, round in the air.
      - scale: { keys: [[0, [1, 1, 1]], [0.45, [1.25, 0.7, 1.25]], [0.55, [1, 1, 1]],
                        [1.45, [1.25, 0.7, 1.25]], [1.55, [1, 1, 1]]], interpolation: step }
      - rotate: { keys: [[0, { axis: [0, 1, 0], angle: 0 }], [2, { axis: [0, 1, 0], angle: 170 }]] }
      - translate:
          keys: [[0, [-1.5, 2.2, 0]], [0.5, [-0.75, 0.35, 0]], [1, [0, 2.0, 0]],
                 [1.5, [0.75, 0.35, 0]], [2, [1.5, 2.2, 0]]]
          interpolation: smooth
