# Model files with their textures: glTF (a data-URI picture with a nearest,
# clamped sampler; a GLB picture in a buffer view tinted by its factor and
# glowing; a texture transform; a normal-mapped cube with tangents computed
# and one with tangents read), OBJ (map_Kd, bump, norm) and PLY (u v).
image: { width: 128, height: 64 }
camera: { position: [3.3, 0.6, 5.2], look_at: [3.3, 0, 0], fov: 40 }
background: [0.3, 0.35, 0.45]
lights:
  - point: { position: [2, 6, 8], color: 0.9 }
objects:
  - import: { file: textured_quad.gltf }
  - import: { file: textured_quad.glb }
    transform: [{ translate: [1.2, 0, 0] }]
  - import: { file: transform_quad.gltf }
    transform: [{ translate: [2.4, 0, 0] }]
  - import: { file: normal_cube.gltf }
    transform: [{ rotate: [-20, 30, 0] }, { translate: [4.5, 0.5, 0] }]
  - import: { file: normal_cube_tangents.gltf }
    transform: [{ rotate: [-20, 30, 0] }, { translate: [6, 0.5, 0] }]
  - mesh: { file: textured.obj }
    transform: [{ scale: 0.6 }, { translate: [0, -1.3, 0] }]
  - mesh: { file: textured.ply }
    material: { color: { image: { file: texels.png, mapping: uv, filter: nearest } } }
    transform: [{ translate: [4, -1.3, 0] }]
