camera: { position: [0, 0, -5], look_at: [0, 0, 0] }
objects: []
name: ÿþ
