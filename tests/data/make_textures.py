#!/usr/bin/env python3
"""Writes the small pictures the texture tests read, and the models that wear
them. It is rerun by hand only to change those files, and writes them into its
own folder (tests/data/) from wherever it is started.

Every picture follows a formula, so each texel is known exactly: texels.png
gives each of its 4 x 4 texels its own colour, grey16.png holds four 16-bit
levels, heights.png and bumps_normal.png are one dome as a height and as a
tangent-space normal map, and metal_rough.png is glTF's metallic and roughness
channels at their extremes. The models are a unit quad in the z = 0 plane (in
glTF, OBJ and PLY) and a unit cube centred on the origin, plus malformed files
for the error tests. A check at the end reads everything back.

Orientations, which the tests rely on:
- glTF texture coordinates have (0, 0) at the picture's top-left and v growing
  down the picture; OBJ's vt and PLY's u v / s t have v growing up. Both put
  the picture upright on the quad: its top row along y = 1, its left column
  along x = 0.
- In the normal map, red is x along +u (right in the picture), green is y
  towards the picture's top (the glTF normal texture convention, "+Y is up"),
  blue is z out of the surface.
"""
import base64, json, math, os, struct, zlib

os.chdir(os.path.dirname(os.path.abspath(__file__)))

# Pictures.

SIGNATURE = b"\x89PNG\r\n\x1a\n"
COLOUR_TYPE = {1: 0, 3: 2, 4: 6}  # grey, RGB, RGBA, by samples per texel

def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

def png(width, height, texel, channels=3, depth=8):
    """A picture whose texel(i, j) gives the samples of column i, row j (row 0 on top)."""
    sample = ">%d%s" % (channels, "B" if depth == 8 else "H")
    rows = b"".join(b"\0" + b"".join(struct.pack(sample, *texel(i, j)) for i in range(width))
                    for j in range(height))
    header = struct.pack(">IIBBBBB", width, height, depth, COLOUR_TYPE[channels], 0, 0, 0)
    return SIGNATURE + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")

def byte(x):
    """0..1 to 0..255, halves rounded up."""
    return int(math.floor(x * 255 + 0.5))

def texel_colour(i, j):
    return (40 + 60 * i, 40 + 60 * j, 200)

def grey_level(i, j):
    return ((1000, 1001), (30000, 65535))[j][i],

DOME_SIZE, DOME_RADIUS = 16, 0.4

def dome(i, j):
    """Offset (du, dv) of texel (i, j)'s centre from the picture's centre, with
    v measured up from the bottom row, and its distance r from the centre."""
    du = (i + 0.5) / DOME_SIZE - 0.5
    dv = 0.5 - (j + 0.5) / DOME_SIZE
    return du, dv, math.hypot(du, dv)

def bump_normal(i, j):
    # Inside the dome the normal leans away from its centre, as on a hill:
    # right of the centre red is above 128 (+u), above the centre (towards the
    # picture's top row) green is above 128. Outside it is flat, (128, 128, 255).
    du, dv, r = dome(i, j)
    n = (1.5 * du, 1.5 * dv, 1.0) if r < DOME_RADIUS else (0.0, 0.0, 1.0)
    length = math.sqrt(sum(c * c for c in n))
    return tuple(byte((c / length + 1) / 2) for c in n)

def dome_height(i, j):
    # A paraboloid, 255 at the centre and 0 at r = 0.4: the height whose slope
    # the normal map's 1.5 * d tilts follow.
    r = dome(i, j)[2]
    level = byte(1 - (r / DOME_RADIUS) ** 2) if r < DOME_RADIUS else 0
    return level, level, level

def metal_rough(i, j):
    # glTF reads roughness from green and metallic from blue.
    return 0, 255 * (1 - j), 255 * i

PICTURES = [
    ("texels.png", 4, 4, texel_colour, 3, 8),
    ("grey16.png", 2, 2, grey_level, 1, 16),
    ("bumps_normal.png", DOME_SIZE, DOME_SIZE, bump_normal, 3, 8),
    ("heights.png", DOME_SIZE, DOME_SIZE, dome_height, 3, 8),
    ("metal_rough.png", 2, 2, metal_rough, 3, 8),
]

def pictures():
    for name, width, height, texel, channels, depth in PICTURES:
        with open(name, "wb") as f:
            f.write(png(width, height, texel, channels, depth))
    # Cut off inside the IDAT chunk, so the picture data and its CRC are lost.
    with open("corrupt.png", "wb") as f:
        f.write(open("texels.png", "rb").read()[:60])

# Geometry.

def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])

# The unit quad, counter-clockwise seen from +z, with glTF texture coordinates.
QUAD_P = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
QUAD_UV = [(0, 1), (1, 1), (1, 0), (0, 0)]
QUAD_I = [0, 1, 2, 0, 2, 3]

def cube(tangents=False):
    """The cube from -0.5 to 0.5 as six faces of four vertices, each face seen
    from outside with its "up" direction at the top of the picture: +y for the
    sides, -z for the top face, +z for the bottom one."""
    faces = [((1, 0, 0), (0, 1, 0)), ((-1, 0, 0), (0, 1, 0)), ((0, 1, 0), (0, 0, -1)),
             ((0, -1, 0), (0, 0, 1)), ((0, 0, 1), (0, 1, 0)), ((0, 0, -1), (0, 1, 0))]
    p, n, uv, t, indices = [], [], [], [], []
    for normal, up in faces:
        right = cross(up, normal)  # the direction of growing u
        base = len(p)
        for s, r, corner in ((-1, -1, (0, 1)), (1, -1, (1, 1)), (1, 1, (1, 0)), (-1, 1, (0, 0))):
            p.append(tuple(0.5 * (normal[k] + s * right[k] + r * up[k]) for k in range(3)))
            n.append(normal)
            uv.append(corner)
            # w = +1: cross(normal, tangent) * w is "up", the way to the top of
            # the picture, where the glTF v coordinate shrinks (the normal
            # map's green axis); it is not the way v grows.
            t.append(right + (1,))
        indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    attributes = [("POSITION", "VEC3", p), ("NORMAL", "VEC3", n), ("TEXCOORD_0", "VEC2", uv)]
    if tangents:
        attributes.append(("TANGENT", "VEC4", t))
    return attributes, indices

def quad():
    return [("POSITION", "VEC3", QUAD_P), ("NORMAL", "VEC3", [(0, 0, 1)] * 4),
            ("TEXCOORD_0", "VEC2", QUAD_UV)], QUAD_I

# glTF.

NEAREST, CLAMP_TO_EDGE, REPEAT = 9728, 33071, 10497

def layout(attributes, indices):
    """Packs float attributes, then 16-bit indices, into one buffer: returns its
    bytes, the buffer views, the accessors and the primitive."""
    data, views, accessors, primitive = b"", [], [], {"attributes": {}}
    def add(blob, accessor):
        nonlocal data
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(blob)})
        accessors.append(dict(accessor, bufferView=len(views) - 1))
        data += blob
        return len(accessors) - 1
    for name, kind, rows in attributes:
        blob = b"".join(struct.pack("<%df" % len(r), *r) for r in rows)
        accessor = {"componentType": 5126, "count": len(rows), "type": kind}
        if name == "POSITION":
            accessor["min"] = [min(r[k] for r in rows) for k in range(3)]
            accessor["max"] = [max(r[k] for r in rows) for k in range(3)]
        primitive["attributes"][name] = add(blob, accessor)
    primitive["indices"] = add(struct.pack("<%dH" % len(indices), *indices),
                               {"componentType": 5123, "count": len(indices), "type": "SCALAR"})
    primitive["material"] = 0
    return data, views, accessors, primitive

def document(mesh, material, images, textures, samplers=None, name="quad"):
    data, views, accessors, primitive = layout(*mesh)
    doc = {
        "asset": {"version": "2.0", "generator": "strahl tests/data/make_textures.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": name, "mesh": 0}],
        "meshes": [{"name": name, "primitives": [primitive]}],
        "materials": [material],
        "textures": textures,
        "images": images,
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    if samplers:
        doc["samplers"] = samplers
    return doc, data

def write_json(name, doc):
    with open(name, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")

def pbr(name, base=(1, 1, 1, 1), metallic=0, roughness=1, **textures):
    return {"name": name, "pbrMetallicRoughness": dict(
        textures, baseColorFactor=list(base), metallicFactor=metallic, roughnessFactor=roughness)}

def gltf():
    nearest = [{"magFilter": NEAREST, "minFilter": NEAREST, "wrapS": CLAMP_TO_EDGE, "wrapT": CLAMP_TO_EDGE}]
    embedded = [{"uri": "data:image/png;base64," + base64.b64encode(open("texels.png", "rb").read()).decode()}]
    texels = pbr("texels", baseColorTexture={"index": 0})
    write_json("textured_quad.gltf", document(quad(), texels, embedded, [{"sampler": 0, "source": 0}], nearest)[0])

    # The same quad as binary glTF, its picture in the BIN chunk after the
    # geometry, a tinted base colour and the picture as emission too.
    glowing = pbr("texels", base=(1, 0.5, 0.5, 1), baseColorTexture={"index": 0})
    glowing.update(emissiveTexture={"index": 0}, emissiveFactor=[0.25, 0.25, 0.25])
    doc, data = document(quad(), glowing, [], [{"source": 0}])
    picture = open("texels.png", "rb").read()
    doc["bufferViews"].append({"buffer": 0, "byteOffset": len(data), "byteLength": len(picture)})
    doc["images"] = [{"bufferView": len(doc["bufferViews"]) - 1, "mimeType": "image/png"}]
    data += picture
    doc["buffers"] = [{"byteLength": len(data)}]
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_chunk = data + b"\0" * (-len(data) % 4)
    with open("textured_quad.glb", "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(bin_chunk)))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(bin_chunk), b"BIN\0") + bin_chunk)

    # The right half of the picture stretched over the quad: u' = 0.5 + 0.5 u.
    moved = pbr("texels", baseColorTexture={"index": 0, "extensions": {
        "KHR_texture_transform": {"offset": [0.5, 0], "scale": [0.5, 1]}}})
    repeat = [{"magFilter": NEAREST, "minFilter": NEAREST, "wrapS": REPEAT, "wrapT": REPEAT}]
    doc = document(quad(), moved, [{"uri": "texels.png"}], [{"sampler": 0, "source": 0}], repeat)[0]
    doc["extensionsUsed"] = ["KHR_texture_transform"]
    write_json("transform_quad.gltf", doc)

    bumpy = pbr("bumpy", base=(0.8, 0.8, 0.8, 1), roughness=0.5)
    bumpy["normalTexture"] = {"index": 0, "scale": 1}
    for name, tangents in (("normal_cube.gltf", False), ("normal_cube_tangents.gltf", True)):
        write_json(name, document(cube(tangents), bumpy, [{"uri": "bumps_normal.png"}], [{"source": 0}],
                                  name="cube")[0])

    metal = pbr("metal", base=(0.9, 0.6, 0.2, 1), metallic=1, metallicRoughnessTexture={"index": 0})
    write_json("metal_quad.gltf", document(quad(), metal, [{"uri": "metal_rough.png"}], [{"source": 0}])[0])

    # Broken: a texture that is not there, a picture that is not there, and a
    # picture that is cut short.
    wrong = pbr("texels", baseColorTexture={"index": 7})
    write_json("bad_texture_index.gltf", document(quad(), wrong, [{"uri": "texels.png"}], [{"source": 0}])[0])
    for name, uri in (("missing_image.gltf", "no_such_picture.png"), ("corrupt_image.gltf", "corrupt.png")):
        write_json(name, document(quad(), texels, [{"uri": uri}], [{"source": 0}])[0])

# OBJ and PLY, whose texture coordinates have v growing up the picture.

def obj():
    with open("textured.mtl", "w") as f:
        f.write("# The texel picture as colour and glow, a height map as bump, and a normal map.\n"
                "newmtl texels\nKd 1 1 1\nmap_Kd texels.png\nKe 0.5 0.5 0.5\nmap_Ke texels.png\n\n"
                "newmtl bumpy\nKd 0.8 0.8 0.8\nbump -bm 0.5 heights.png\n\n"
                "newmtl mapped_normal\nKd 0.8 0.8 0.8\nnorm bumps_normal.png\n")
    with open("textured.obj", "w") as f:
        f.write("# Three unit quads facing +z, at x = 0, 2 and 4, each in its own material.\n"
                "mtllib textured.mtl\no textured\n")
        for x in (0, 2, 4):
            for p in QUAD_P:
                f.write("v %g %g %g\n" % (p[0] + x, p[1], p[2]))
        for p in QUAD_P:
            f.write("vt %g %g\n" % p[:2])
        f.write("vn 0 0 1\n")
        for k, material in enumerate(("texels", "bumpy", "mapped_normal")):
            f.write("usemtl %s\nf" % material)
            for i in range(4):
                f.write(" %d/%d/1" % (4 * k + i + 1, i + 1))
            f.write("\n")

def ply():
    for name, (u, v) in (("textured.ply", "uv"), ("textured_st.ply", "st")):
        with open(name, "w") as f:
            f.write("ply\nformat ascii 1.0\ncomment a unit quad facing +z, %s %s with v up\n" % (u, v)
                    + "element vertex 4\n" + "".join("property float %s\n" % c for c in ("x", "y", "z", u, v))
                    + "element face 1\nproperty list uchar int vertex_indices\nend_header\n")
            for p in QUAD_P:
                f.write("%g %g %g %g %g\n" % (p + p[:2]))
            f.write("4 0 1 2 3\n")

# Reading everything back.

def read_png(name):
    """Decodes a picture of the kind written here, checking every chunk's CRC."""
    blob = open(name, "rb").read()
    assert blob[:8] == SIGNATURE, name
    pos, chunks = 8, []
    while pos < len(blob):
        length, = struct.unpack(">I", blob[pos:pos + 4])
        body = blob[pos + 4:pos + 8 + length]
        crc = blob[pos + 8 + length:pos + 12 + length]
        assert len(body) == 4 + length and crc == struct.pack(">I", zlib.crc32(body)), name
        chunks.append((body[:4], body[4:]))
        pos += 12 + length
    assert [kind for kind, _ in chunks] == [b"IHDR", b"IDAT", b"IEND"], name
    width, height, depth, colour, _, _, _ = struct.unpack(">IIBBBBB", chunks[0][1])
    channels = {0: 1, 2: 3, 6: 4}[colour]
    stride = width * channels * depth // 8
    raw = zlib.decompress(chunks[1][1])
    assert len(raw) == height * (stride + 1), name
    rows = [raw[j * (stride + 1):(j + 1) * (stride + 1)] for j in range(height)]
    assert all(row[0] == 0 for row in rows), name
    sample = ">%d%s" % (width * channels, "B" if depth == 8 else "H")
    return width, height, depth, channels, [struct.unpack(sample, row[1:]) for row in rows]

def read_gltf(name):
    """The JSON and the buffer of a .gltf or .glb file, checking the GLB's framing."""
    blob = open(name, "rb").read()
    if not name.endswith(".glb"):
        doc = json.loads(blob)
        uri = doc["buffers"][0]["uri"]
        prefix = "data:application/octet-stream;base64,"
        assert uri.startswith(prefix), name
        return doc, base64.b64decode(uri[len(prefix):])
    magic, version, total = struct.unpack("<III", blob[:12])
    assert magic == 0x46546C67 and version == 2 and total == len(blob), name
    js_length, js_kind = struct.unpack("<I4s", blob[12:20])
    assert js_kind == b"JSON" and js_length % 4 == 0, name
    bin_at = 20 + js_length
    bin_length, bin_kind = struct.unpack("<I4s", blob[bin_at:bin_at + 8])
    assert bin_kind == b"BIN\0" and bin_length % 4 == 0 and bin_at + 8 + bin_length == total, name
    doc = json.loads(blob[20:bin_at])
    data = blob[bin_at + 8:]
    assert doc["buffers"][0]["byteLength"] <= len(data) < doc["buffers"][0]["byteLength"] + 4, name
    return doc, data[:doc["buffers"][0]["byteLength"]]

def accessor_rows(doc, data, index):
    accessor = doc["accessors"][index]
    view = doc["bufferViews"][accessor["bufferView"]]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[accessor["type"]]
    code, size = {5126: ("f", 4), 5123: ("H", 2)}[accessor["componentType"]]
    start = view["byteOffset"] + accessor.get("byteOffset", 0)
    assert start + accessor["count"] * width * size <= view["byteOffset"] + view["byteLength"]
    return [struct.unpack_from("<%d%s" % (width, code), data, start + k * width * size)
            for k in range(accessor["count"])]

def check_gltf(name):
    doc, data = read_gltf(name)
    assert doc["asset"]["version"] == "2.0" and doc["buffers"][0]["byteLength"] == len(data), name
    for view in doc["bufferViews"]:
        assert view["byteOffset"] % 4 == 0 and view["byteOffset"] + view["byteLength"] <= len(data), name
    primitive = doc["meshes"][0]["primitives"][0]
    rows = {key: accessor_rows(doc, data, index) for key, index in primitive["attributes"].items()}
    indices = [i for i, in accessor_rows(doc, data, primitive["indices"])]
    position = doc["accessors"][primitive["attributes"]["POSITION"]]
    assert position["min"] == [min(p[k] for p in rows["POSITION"]) for k in range(3)], name
    assert position["max"] == [max(p[k] for p in rows["POSITION"]) for k in range(3)], name
    for t in range(0, len(indices), 3):
        p, n, uv = ([rows[key][i] for i in indices[t:t + 3]] for key in ("POSITION", "NORMAL", "TEXCOORD_0"))
        e1, e2 = ([p[k][c] - p[0][c] for c in range(3)] for k in (1, 2))
        assert sum(a * b for a, b in zip(cross(e1, e2), n[0])) > 0, name  # counter-clockwise from outside
        # Which way u and v grow along the triangle, from its texture coordinates.
        du1, dv1, du2, dv2 = uv[1][0] - uv[0][0], uv[1][1] - uv[0][1], uv[2][0] - uv[0][0], uv[2][1] - uv[0][1]
        det = du1 * dv2 - du2 * dv1
        along_u = [(dv2 * e1[c] - dv1 * e2[c]) / det for c in range(3)]
        along_v = [(du1 * e2[c] - du2 * e1[c]) / det for c in range(3)]
        if "TANGENT" in rows:
            tangent = rows["TANGENT"][indices[t]]
            bitangent = [c * tangent[3] for c in cross(n[0], tangent[:3])]
            assert list(tangent[:3]) == along_u and bitangent == [-c for c in along_v], name
    # Each texture and picture reference resolves, except where broken on purpose.
    material = doc["materials"][0]
    infos = [material.get(key) for key in ("normalTexture", "emissiveTexture")]
    infos += [material["pbrMetallicRoughness"].get(key) for key in ("baseColorTexture", "metallicRoughnessTexture")]
    for info in filter(None, infos):
        assert (info["index"] < len(doc["textures"])) == (name != "bad_texture_index.gltf"), name
    for texture in doc["textures"]:
        assert texture["source"] < len(doc["images"]), name
        assert "sampler" not in texture or texture["sampler"] < len(doc["samplers"]), name
    for image in doc["images"]:
        if "bufferView" in image:
            view = doc["bufferViews"][image["bufferView"]]
            picture = data[view["byteOffset"]:view["byteOffset"] + view["byteLength"]]
            assert image["mimeType"] == "image/png" and picture == open("texels.png", "rb").read(), name
        elif image["uri"].startswith("data:"):
            assert base64.b64decode(image["uri"].split(",", 1)[1]) == open("texels.png", "rb").read(), name
        else:
            assert os.path.exists(image["uri"]) == (name != "missing_image.gltf"), name

def check():
    for name, width, height, texel, channels, depth in PICTURES:
        expected = [tuple(s for i in range(width) for s in texel(i, j)) for j in range(height)]
        assert read_png(name) == (width, height, depth, channels, expected), name
    try:
        read_png("corrupt.png")
    except (AssertionError, struct.error, zlib.error):
        pass
    else:
        raise AssertionError("corrupt.png decodes")
    for name in ("textured_quad.gltf", "textured_quad.glb", "transform_quad.gltf", "normal_cube.gltf",
                 "normal_cube_tangents.gltf", "metal_quad.gltf", "bad_texture_index.gltf",
                 "missing_image.gltf", "corrupt_image.gltf"):
        check_gltf(name)

pictures(); gltf(); obj(); ply(); check()
