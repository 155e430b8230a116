camera: { position: [0, 0, 0], look_at: [0, 0, 1], projection: orthographic, view_height: 0 }
objects: []
