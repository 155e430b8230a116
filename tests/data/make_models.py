#!/usr/bin/env python3
"""Writes the small model files the tests read (run from tests/data/).

Every file describes simple, exactly known geometry: a unit cube from (0, 0, 0)
to (1, 1, 1) in each mesh format, a smooth-shaded octahedron, a glTF scene with
a camera and a light, and malformed files for the error tests.
"""
import base64, json, math, struct

CUBE_V = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
# Counter-clockwise seen from outside, as quads of vertex indices.
CUBE_Q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
CUBE_T = [t for q in CUBE_Q for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]

def obj():
    with open("cube.mtl", "w") as f:
        f.write("# A red, slightly shiny material.\nnewmtl red\nKd 0.8 0.1 0.1\nKs 0.3 0.3 0.3\nNs 50\nillum 2\n")
    with open("cube.obj", "w") as f:
        f.write("# A unit cube of six quads, with its material.\nmtllib cube.mtl\no cube\n")
        for v in CUBE_V:
            f.write("v %g %g %g\n" % v)
        f.write("usemtl red\n")
        for q in CUBE_Q:
            f.write("f %d %d %d %d\n" % tuple(i + 1 for i in q))
    # An octahedron with vertex normals: smooth shading from the file.
    v = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    faces = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    with open("octahedron.obj", "w") as f:
        f.write("# An octahedron whose vertex normals point away from the centre.\n")
        for p in v:
            f.write("v %g %g %g\n" % p)
        for p in v:
            f.write("vn %g %g %g\n" % p)
        for t in faces:
            f.write("f %d//%d %d//%d %d//%d\n" % tuple(i + 1 for i in t for _ in (0, 1)))
    with open("broken.obj", "w") as f:
        f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 zero\nf 1 2 3\n")
    with open("degenerate.obj", "w") as f:
        f.write("# One good triangle, one without area, one with a NaN vertex.\n"
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv nan 0 0\nf 1 2 3\nf 1 2 4\nf 1 2 5\n")

def ply():
    header = "ply\nformat %s 1.0\ncomment a unit cube\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n"
    with open("cube_ascii.ply", "w") as f:
        f.write(header % "ascii")
        for v in CUBE_V:
            f.write("%g %g %g\n" % v)
        for q in CUBE_Q:
            f.write("4 %d %d %d %d\n" % q)
    with open("cube_binary.ply", "wb") as f:
        f.write((header % "binary_little_endian").encode())
        for v in CUBE_V:
            f.write(struct.pack("<3f", *v))
        for q in CUBE_Q:
            f.write(struct.pack("<B4i", 4, *q))
    with open("broken.ply", "w") as f:
        f.write(header % "ascii")
        for v in CUBE_V[:7]:
            f.write("%g %g %g\n" % v)
        f.write("1 1 one\n")

def normal(t):
    a, b, c = (CUBE_V[i] for i in t)
    u = [b[k] - a[k] for k in range(3)]
    w = [c[k] - a[k] for k in range(3)]
    return (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])

def stl():
    with open("cube_ascii.stl", "w") as f:
        f.write("solid cube\n")
        for t in CUBE_T:
            f.write("  facet normal %g %g %g\n    outer loop\n" % normal(t))
            for i in t:
                f.write("      vertex %g %g %g\n" % CUBE_V[i])
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid cube\n")
    # The first facet's second vertex misspelt, on line 5.
    with open("broken.stl", "w") as f:
        f.write("solid broken\n  facet normal 0 0 1\n    outer loop\n")
        f.write("      vertex 0 0 0\n      vertx 1 0 0\n      vertex 0 1 0\n")
        f.write("    endloop\n  endfacet\nendsolid broken\n")
    with open("cube_binary.stl", "wb") as f:
        f.write(b"binary unit cube".ljust(80, b" "))
        f.write(struct.pack("<I", len(CUBE_T)))
        for t in CUBE_T:
            f.write(struct.pack("<3f", *normal(t)))
            for i in t:
                f.write(struct.pack("<3f", *CUBE_V[i]))
            f.write(b"\0\0")

def gltf():
    positions = b"".join(struct.pack("<3f", *v) for v in CUBE_V)
    indices = b"".join(struct.pack("<3H", *t) for t in CUBE_T)
    data = positions + indices
    def document(buffer):
        return {
            "asset": {"version": "2.0", "generator": "strahl tests/data/make_models.py"},
            "scene": 0,
            "scenes": [{"nodes": [0, 3, 4]}],
            "nodes": [
                {"name": "cubes", "children": [1, 2]},
                {"name": "left", "mesh": 0, "translation": [-1.5, 0, 0]},
                {"name": "right", "mesh": 0, "translation": [0.5, 0, 0],
                 "rotation": [0, math.sin(math.pi / 8), 0, math.cos(math.pi / 8)], "scale": [1, 1.5, 1]},
                {"name": "eye", "camera": 0, "translation": [0, 1.5, 6]},
                {"name": "lamp", "extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [2, 5, 4]},
            ],
            "meshes": [{"name": "cube", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
            "materials": [{"name": "gold", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.75, 0.3, 1.0],
                                                                     "metallicFactor": 0.5, "roughnessFactor": 0.4}}],
            "cameras": [{"name": "eye", "type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}],
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "color": [1, 1, 1], "intensity": 1}]}},
            "buffers": [buffer],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
                {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)},
            ],
            "accessors": [
                {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
                {"bufferView": 1, "componentType": 5123, "count": len(indices) // 2, "type": "SCALAR"},
            ],
        }
    embedded = {"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}
    with open("cubes.gltf", "w") as f:
        json.dump(document(embedded), f, indent=1)
    # The same as binary glTF: JSON chunk, then the buffer as BIN chunk.
    js = json.dumps(document({"byteLength": len(data)})).encode()
    js += b" " * (-len(js) % 4)
    bin_chunk = data + b"\0" * (-len(data) % 4)
    total = 12 + 8 + len(js) + 8 + len(bin_chunk)
    with open("cubes.glb", "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(bin_chunk), b"BIN\0") + bin_chunk)
    with open("truncated.glb", "wb") as f:
        f.write(open("cubes.glb", "rb").read()[:100])

def nff():
    with open("sample.nff", "w") as f:
        f.write("# A small NFF scene with one of each entity.\n"
                "b 0.2 0.3 0.5\nv\nfrom 0 2 6\nat 0 0.5 0\nup 0 1 0\nangle 45\nhither 0.1\nresolution 48 48\n"
                "l 4 6 5\nl -4 5 3\n"
                "f 0.8 0.8 0.8 0.8 0.1 20 0 1\np 4\n-3 0 -3\n-3 0 3\n3 0 3\n3 0 -3\n"
                "f 0.9 0.2 0.1 0.7 0.3 40 0 1\ns -1 0.6 0 0.6\n"
                "f 0.1 0.4 0.9 0.7 0.3 40 0 1\nc 1 0 0 0.5 1 1.2 0 0\n"
                "f 0.2 0.8 0.3 0.7 0.2 30 0 1\npp 3\n-0.5 0 1.5 0 1 0\n0.5 0 1.5 0 1 0\n0 0.8 1.2 0 0.6 0.8\n")

obj(); ply(); stl(); gltf(); nff()
