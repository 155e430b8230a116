animation: { frames: 4, fps: 2 }
camera: { position: { keys: [[0, [0, 0, -5]], [1, [1, 0, -5]]], interpolation: smooth }, look_at: [0, 0, 0] }
lights: [{ point: { position: [0, 5, -5], color: { keys: [[0, "#ffffff"], [2, [0, 0, 1]]] } } }]
objects:
  - sphere: {}
    transform: [{ rotate: { keys: [[0, { axis: [0, 1, 0], angle: 0 }], [1, { axis: [1, 0, 0], angle: 90 }]], interpolation: smooth } },
                { scale: { keys: [[0, 1], [0.5, 2]], interpolation: step } }]
