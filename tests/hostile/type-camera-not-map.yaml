camera: [0, 0, 0]
objects: []
