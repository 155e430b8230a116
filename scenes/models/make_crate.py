#!/usr/bin/env python3
"""Writes crate.gltf and its two pictures (crate.png, crate_normal.png): a
wooden crate for scenes/textures.yaml, a cube whose faces carry a picture of
planks framed by a border, with a normal map that sinks the gaps between
the planks. Deterministic and stdlib only; rerun by hand only to change it.
"""

import base64
import json
import math
import os
import struct
import zlib

SIZE = 128


def png(path, width, height, rows):
    """An 8-bit RGB PNG of `rows` (lists of (r, g, b) tuples, top row first)."""
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in rows)

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def grain(x, y):
    """A cheap wood grain: wavy bands along x, from a few sines."""
    wave = math.sin(y * 0.9 + math.sin(x * 0.05) * 3.0 + math.sin(x * 0.013 + y * 0.2) * 2.0)
    return 0.5 + 0.5 * wave


def depth(x, y):
    """How deep the surface lies at texel (x, y): 1 in the gaps between
    planks and around the frame, 0 on the wood."""
    border = 10
    if x < border or y < border or x >= SIZE - border or y >= SIZE - border:
        edge = min(x, y, SIZE - 1 - x, SIZE - 1 - y)
        return 1.0 if edge in (border - 1, border - 2) else 0.0
    plank = (y - border) % 27
    return 1.0 if plank in (0, 1) else 0.0


def colour(x, y):
    g = grain(x, y)
    frame = min(x, y, SIZE - 1 - x, SIZE - 1 - y) < 10
    base = (0.55, 0.36, 0.2) if frame else (0.72, 0.52, 0.3)
    shade = 0.35 if depth(x, y) > 0 else 0.8 + 0.2 * g
    return tuple(round(255 * min(1.0, c * shade)) for c in base)


def normal(x, y):
    # The slope of the depth, as a tangent-space normal (x along +u, y
    # along +v: up the picture).
    dx = depth(min(x + 1, SIZE - 1), y) - depth(max(x - 1, 0), y)
    dy = depth(x, max(y - 1, 0)) - depth(x, min(y + 1, SIZE - 1))
    n = (dx * 0.8, dy * 0.8, 1.0)
    length = math.sqrt(sum(c * c for c in n))
    return tuple(round(255 * (c / length + 1) / 2) for c in n)


def cube():
    """24 vertices (4 a face), normals, glTF uvs (0, 0 at a face's top-left
    seen from outside) and 36 indices."""
    faces = [  # normal, up, right
        ((0, 0, 1), (0, 1, 0), (1, 0, 0)),
        ((0, 0, -1), (0, 1, 0), (-1, 0, 0)),
        ((1, 0, 0), (0, 1, 0), (0, 0, -1)),
        ((-1, 0, 0), (0, 1, 0), (0, 0, 1)),
        ((0, 1, 0), (0, 0, -1), (1, 0, 0)),
        ((0, -1, 0), (0, 0, 1), (1, 0, 0)),
    ]
    positions, normals, uvs, indices = [], [], [], []
    for n, up, right in faces:
        base = len(positions)
        for (u, v) in ((0, 0), (1, 0), (1, 1), (0, 1)):
            # (u, v) in glTF's sense: v grows down the face.
            p = [0.5 * n[k] + (u - 0.5) * right[k] + (0.5 - v) * up[k] for k in range(3)]
            positions.append(p)
            normals.append(list(n))
            uvs.append([u, v])
        indices += [base, base + 3, base + 2, base, base + 2, base + 1]
    return positions, normals, uvs, indices


def main():
    os.chdir(os.path.dirname(os.path.abspath(__file__)))
    png("crate.png", SIZE, SIZE, [[colour(x, y) for x in range(SIZE)] for y in range(SIZE)])
    png("crate_normal.png", SIZE, SIZE, [[normal(x, y) for x in range(SIZE)] for y in range(SIZE)])
    positions, normals, uvs, indices = cube()
    blob = (b"".join(struct.pack("<3f", *p) for p in positions)
            + b"".join(struct.pack("<3f", *n) for n in normals)
            + b"".join(struct.pack("<2f", *t) for t in uvs)
            + b"".join(struct.pack("<H", i) for i in indices))
    n = len(positions)
    views = [(0, 12 * n, 34962), (12 * n, 12 * n, 34962), (24 * n, 8 * n, 34962),
             (32 * n, 2 * len(indices), 34963)]
    gltf = {
        "asset": {"version": "2.0", "generator": "strahl scenes/models/make_crate.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "crate"}],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
            "indices": 3, "material": 0}]}],
        "materials": [{
            "name": "crate",
            "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                     "metallicFactor": 0, "roughnessFactor": 0.6},
            "normalTexture": {"index": 1, "scale": 1}}],
        "textures": [{"source": 0}, {"source": 1}],
        "images": [{"uri": "crate.png"}, {"uri": "crate_normal.png"}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": l, "target": t} for o, l, t in views],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
             "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": len(indices), "type": "SCALAR"},
        ],
    }
    with open("crate.gltf", "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
