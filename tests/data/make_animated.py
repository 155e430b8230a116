#!/usr/bin/env python3
"""Writes animated.gltf, the animated glTF scene tests/gltf_animation.rs reads
(run from tests/data/).

Its keys are chosen so that every pose the test checks is worked out by hand
(the test says how). Nodes, with one triangle as the mesh of some:

- 0 `slider`: LINEAR translation, (0, 0, 0) at 0 s, (2, 0, 0) at 1 s,
  (2, 4, 0) at 2 s; its child 1 `lamp` (a point light) sits 3 above it.
- 2 `stepper`: at rest at (0, 0, -3); STEP scale 2 from 0.5 s, (1, 3, 1) from
  1.5 s, 0 (not drawn) from 3 s.
- 3 `spline`: CUBICSPLINE translation from (0, 0, 0) at 0 s to (4, 0, 0) at
  2 s, leaving with tangent (0, 3, 0), arriving with (0, -3, 0); the unused
  tangents (the first key's in, the last's out) are (5, 5, 5).
- 4 `turner`: LINEAR rotation by 90 degrees about +y over 1 s, the second key
  stored as -q (the same rotation; the shorter arc must be taken); its
  children 5 `arm` (fixed, 2 along +x) and 6 `eye` (a camera, LINEAR
  translation from (0, 1, 5) to (0, 1, 3) over the same second).

Animation 0 moves the slider, stepper and spline, animation 1 the turner and
the eye; both play at once.
"""
import base64, json, math, struct

def floats(values):
    return b"".join(struct.pack("<%df" % len(v), *v) for v in values)

S45 = math.sin(math.pi / 4)
accessors = [
    # (type, values, min/max wanted)
    ("VEC3", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], True),                   # 0 triangle
    ("SCALAR", [(0,), (1,), (2,)], True),                                # 1 slider times
    ("VEC3", [(0, 0, 0), (2, 0, 0), (2, 4, 0)], False),                  # 2 slider translations
    ("SCALAR", [(0.5,), (1.5,), (3,)], True),                            # 3 stepper times
    ("VEC3", [(2, 2, 2), (1, 3, 1), (0, 0, 0)], False),                  # 4 stepper scales
    ("SCALAR", [(0,), (2,)], True),                                      # 5 spline times
    ("VEC3", [(5, 5, 5), (0, 0, 0), (0, 3, 0),                           # 6 spline (in, value, out)
              (0, -3, 0), (4, 0, 0), (5, 5, 5)], False),
    ("SCALAR", [(0,), (1,)], True),                                      # 7 turner and eye times
    ("VEC4", [(0, 0, 0, 1), (0, -S45, 0, -S45)], False),                 # 8 turner rotations
    ("VEC3", [(0, 1, 5), (0, 1, 3)], False),                             # 9 eye translations
]

data = b""
views, accs = [], []
for i, (kind, values, bounds) in enumerate(accessors):
    chunk = floats(values)
    views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(chunk)})
    acc = {"bufferView": i, "componentType": 5126, "count": len(values), "type": kind}
    if bounds:
        acc["min"] = [min(v[c] for v in values) for c in range(len(values[0]))]
        acc["max"] = [max(v[c] for v in values) for c in range(len(values[0]))]
    accs.append(acc)
    data += chunk

document = {
    "asset": {"version": "2.0", "generator": "strahl tests/data/make_animated.py"},
    "scene": 0,
    "scenes": [{"nodes": [0, 2, 3, 4]}],
    "nodes": [
        {"name": "slider", "mesh": 0, "children": [1]},
        {"name": "lamp", "translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "stepper", "mesh": 0, "translation": [0, 0, -3]},
        {"name": "spline", "mesh": 0},
        {"name": "turner", "children": [5, 6]},
        {"name": "arm", "mesh": 0, "translation": [2, 0, 0]},
        {"name": "eye", "camera": 0, "translation": [0, 1, 5]},
    ],
    "meshes": [{"name": "triangle", "primitives": [{"attributes": {"POSITION": 0}}]}],
    "cameras": [{"name": "eye", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
    "extensionsUsed": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "color": [1, 1, 1], "intensity": 1}]}},
    "animations": [
        {"name": "move",
         "samplers": [{"input": 1, "output": 2, "interpolation": "LINEAR"},
                      {"input": 3, "output": 4, "interpolation": "STEP"},
                      {"input": 5, "output": 6, "interpolation": "CUBICSPLINE"}],
         "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}},
                      {"sampler": 1, "target": {"node": 2, "path": "scale"}},
                      {"sampler": 2, "target": {"node": 3, "path": "translation"}}]},
        {"name": "turn",
         "samplers": [{"input": 7, "output": 8},
                      {"input": 7, "output": 9, "interpolation": "LINEAR"}],
         "channels": [{"sampler": 0, "target": {"node": 4, "path": "rotation"}},
                      {"sampler": 1, "target": {"node": 6, "path": "translation"}}]},
    ],
    "buffers": [{"byteLength": len(data),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
    "bufferViews": views,
    "accessors": accs,
}

with open("animated.gltf", "w") as f:
    json.dump(document, f, indent=1)
    f.write("\n")
