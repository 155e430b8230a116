#!/usr/bin/env python3
"""What textures cost: scenes/textures.yaml (procedural patterns, turbulence
and a bump) and bench/scenes/mapped.yaml (pictures: a checkered floor,
textured glTF crates, a picture by each mapping), each against the same scene
with every pattern replaced by a constant colour; and the memory an
8192 x 8192 picture takes once decoded with its mip-maps.

- Time: each scene and its untextured copy rendered alternately, end to end (loading the models and
  pictures included), at the scene's size and samples on 2 threads, several
  runs; medians and their ratio. The untextured copy keeps every shape and
  light: each pattern becomes its first colour, bumps and normal maps are
  dropped, and a glTF model is read from a copy without its textures.
- Memory: a scene of one sphere wearing an 8192 x 8192 RGBA PNG, rendered at
  16 x 16, its peak resident memory against the same scene without the
  picture; the difference against the decoded size (256 MiB) and the
  decoded size plus mip-maps (341 MiB).

Run from anywhere, after `cargo build --release`:

    python3 bench/texture_cost.py [--runs 5]

It needs pyyaml and numpy (pip) and GNU time (Debian `time`).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time
import zlib
import struct
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
STRAHL = REPO / "target" / "release" / "strahl"
COLOUR_KEYS = ("color", "ambient", "diffuse", "specular", "emission")
WEIGHT_KEYS = ("reflective", "transparency")


def first_colour(pattern):
    """The first constant colour found in a pattern (its first paint)."""
    if isinstance(pattern, dict):
        for key, value in pattern.items():
            if key in ("transform", "turbulence", "axis", "mapping", "file"):
                continue
            found = first_colour(value)
            if found is not None:
                return found
        return None
    if isinstance(pattern, list):
        if len(pattern) == 2 and isinstance(pattern[0], (int, float)) and not isinstance(pattern[1], (int, float)):
            return first_colour(pattern[1])  # a map entry [value, paint]
        if len(pattern) == 3 and all(isinstance(c, (int, float)) for c in pattern):
            return pattern
        for item in pattern:
            found = first_colour(item)
            if found is not None:
                return found
        return None
    return pattern


def flatten_material(m: dict) -> dict:
    m = dict(m)
    for key in COLOUR_KEYS:
        if isinstance(m.get(key), dict):
            m[key] = first_colour(m[key]) or 0.5
    for key in WEIGHT_KEYS:
        if isinstance(m.get(key), dict):
            c = first_colour(m[key])
            m[key] = sum(c) / 3 if isinstance(c, list) else (c or 0)
    m.pop("bump", None)
    m.pop("normal_map", None)
    return m


def untextured_gltf(path: Path) -> Path:
    """A copy of a glTF file beside it with its textures taken away (its
    factors kept), so that the untextured scene draws the same meshes."""
    gltf = json.loads(path.read_text())
    for key in ("textures", "images", "samplers"):
        gltf.pop(key, None)
    for m in gltf.get("materials", []):
        for key in ("normalTexture", "occlusionTexture", "emissiveTexture"):
            m.pop(key, None)
        pbr = m.get("pbrMetallicRoughness", {})
        if pbr.pop("baseColorTexture", None) is not None:
            pbr.setdefault("baseColorFactor", [0.6, 0.42, 0.24, 1])
        pbr.pop("metallicRoughnessTexture", None)
    copy = path.parent / f".{path.stem}-untextured.gltf"
    copy.write_text(json.dumps(gltf))
    return copy


def untextured(scene: dict, folder: Path, made: list[Path]) -> dict:
    scene = dict(scene)
    scene["materials"] = {k: flatten_material(v) for k, v in scene.get("materials", {}).items()}
    objects = []
    for node in scene["objects"]:
        node = dict(node)
        if isinstance(node.get("material"), dict):
            node["material"] = flatten_material(node["material"])
        if "import" in node:
            model = (folder / node["import"]["file"]).resolve()
            copy = untextured_gltf(model)
            made.append(copy)
            node["import"] = {"file": os.path.relpath(copy, folder.resolve())}
        objects.append(node)
    scene["objects"] = objects
    return scene


def render_seconds(scene: Path, out: Path) -> float:
    start = time.perf_counter()
    subprocess.run([str(STRAHL), "render", str(scene), "-o", str(out), "--threads", "2", "--quiet"], check=True)
    return time.perf_counter() - start


def peak_rss_kib(scene: Path, out: Path) -> int:
    result = subprocess.run(["/usr/bin/time", "-f", "%M", str(STRAHL), "render", str(scene), "-o", str(out),
                             "--quiet", "--threads", "1"], check=True, capture_output=True, text=True)
    return int(result.stderr.strip().splitlines()[-1])


def big_png(path: Path, side: int) -> None:
    """An RGBA PNG of side x side: a smooth ramp, cheap to compress."""
    row = bytes(b for x in range(side) for b in (x % 256, (x // 32) % 256, 128, 255))
    raw = b"".join(b"\x00" + row for _ in range(side))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", side, side, 8, 6, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 1))
                     + chunk(b"IEND", b""))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for source in (REPO / "scenes" / "textures.yaml", REPO / "bench" / "scenes" / "mapped.yaml"):
            # Beside the original, so that its relative paths still hold.
            flat = source.parent / f".{source.stem}-untextured.yaml"
            made = [flat]
            plain = untextured(yaml.safe_load(source.read_text()), source.parent, made)
            flat.write_text(yaml.safe_dump(plain, sort_keys=False))
            try:
                textured_s, flat_s = [], []
                for _ in range(args.runs):
                    textured_s.append(render_seconds(source, tmp / "a.png"))
                    flat_s.append(render_seconds(flat, tmp / "b.png"))
            finally:
                for path in made:
                    path.unlink(missing_ok=True)
            t, f = statistics.median(textured_s), statistics.median(flat_s)
            print(f"{source.relative_to(REPO)}, end to end, 2 threads, median of {args.runs}:")
            print(f"  textured   {t:.3f} s  (runs: {', '.join(f'{x:.3f}' for x in textured_s)})")
            print(f"  untextured {f:.3f} s  (runs: {', '.join(f'{x:.3f}' for x in flat_s)})")
            print(f"  ratio      {t / f:.2f}x (target at most 1.30x)")

        side = 8192
        big_png(tmp / "big.png", side)
        camera = "camera: { position: [0, 0, -4], look_at: [0, 0, 0] }\nimage: { width: 16, height: 16 }\n"
        (tmp / "big.yaml").write_text(camera + "objects:\n  - sphere: { center: [0, 0, 0], radius: 1 }\n"
                                      "    material: { color: { image: { file: big.png, mapping: spherical } } }\n")
        (tmp / "plain.yaml").write_text(camera + "objects:\n  - sphere: { center: [0, 0, 0], radius: 1 }\n")
        with_picture = peak_rss_kib(tmp / "big.yaml", tmp / "c.png")
        without = peak_rss_kib(tmp / "plain.yaml", tmp / "d.png")
        decoded = side * side * 4 / 2**20
        extra = (with_picture - without) / 1024
        print(f"{side} x {side} RGBA PNG: peak memory {with_picture / 1024:.0f} MiB, {without / 1024:.0f} MiB "
              f"without it: {extra:.0f} MiB for the picture (decoded {decoded:.0f} MiB, with mip-maps "
              f"{decoded * 4 / 3:.0f} MiB)")


if __name__ == "__main__":
    main()
