camera:
objects: []
