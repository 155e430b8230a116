#!/usr/bin/env python3
"""Benchmark strahl against POV-Ray 3.7 on the same pictures.

What it measures, for every scene (the repository's seed and sphereflake
scenes, and generated scenes of 1k, 10k, 100k and 1M spheres over a plane):

- end-to-end wall time (parsing included) and peak resident memory of both
  renderers, rendering the same picture at 1280x720 with one sample per pixel
  on the same number of threads, measured with GNU time over several runs
  (median time, largest peak memory);
- strahl's ray throughput per core (all rays, and primary rays only);
- how far the two pictures are apart: the share of pixels where any channel
  differs by more than 2 %, with a side-by-side and an amplified difference
  image for looking at it;
- strahl's parallel efficiency from 1 to 2 threads, how its time grows from
  1k to 100k spheres, and its memory per sphere, each against its target.

The POV-Ray twin of every scene is written by the `pov_twin` example
(bench/pov_twin.rs). Results go to the output folder (default bench/out):
results.md, results.csv, time_vs_objects.png, the scenes, renders and logs.

Run it from anywhere:

    python3 bench/run.py            # full benchmark (tens of minutes on 2 cores)
    python3 bench/run.py --quick    # seed, 1k, 10k spheres and sphereflake, 1 run

It installs what it lacks (the Debian packages povray and time, the Python
packages pillow, numpy, matplotlib and pyyaml) unless given --skip-install.
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import math
import os
import random
import re
import shutil
import signal
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

WIDTH, HEIGHT, SAMPLES = 1280, 720, 1
RENDER_TIMEOUT_S = 20 * 60
GNU_TIME = "/usr/bin/time"

SPHERE_COUNTS = (1000, 10_000, 100_000, 1_000_000)
MESH_TRIANGLES = (10_000, 1_000_000)
# CSG of 10 000 small spheres, each beside the same shapes drawn as a plain
# group: a box minus the spheres ("Swiss cheese") and their union.
CSG_SPHERES = 10_000
CSG_SCENES = ("cheese-csg", "cheese-group", "union-csg", "union-group")
# POV-Ray tests every operand of a CSG node for every ray (and every other
# operand of a merge for every hit); the difference ran over 5 minutes at
# full size. These are rendered smaller, by both, and by POV-Ray only once.
CSG_SIZE = (320, 180)
SLOW_TWINS = ("cheese-csg", "union-csg")


def scene_size(scene: str) -> tuple[int, int]:
    """The picture size a scene is benchmarked at."""
    return CSG_SIZE if scene in CSG_SCENES else (WIDTH, HEIGHT)
ALL_SCENES = ("seed", *(f"spheres-{n}" for n in SPHERE_COUNTS), "sphereflake", *(f"mesh-{n}" for n in MESH_TRIANGLES),
              "csg", *CSG_SCENES, "checker", "spot", "fog")
QUICK_SCENES = ("seed", "spheres-1000", "spheres-10000", "sphereflake")
REPO_SCENES = {"seed": REPO / "scenes" / "seed.yaml", "sphereflake": REPO / "scenes" / "sphereflake.yaml",
               "csg": REPO / "scenes" / "csg.yaml", "checker": REPO / "bench" / "scenes" / "checker.yaml",
               "spot": REPO / "bench" / "scenes" / "spot.yaml", "fog": REPO / "bench" / "scenes" / "fog.yaml"}
# The scenes on which strahl's 1-to-2-thread efficiency is measured.
EFFICIENCY_SCENES = ("seed", "spheres-100000")

# A pixel "differs" when any 8-bit channel is more than 2 % of full scale apart.
DIFF_THRESHOLD = 0.02 * 255
DIFF_AMPLIFY = 8

TARGET_SPEEDUP = 10.0
TARGET_SCALING = 2.0
TARGET_EFFICIENCY = 0.90
TARGET_BYTES_PER_SPHERE = 300.0
TARGET_SEED_PRIMARY_MRAYS = 10.0
# CSG over the same shapes as a group, at most this many times the group's time.
TARGET_CHEESE_RATIO = 3.0
TARGET_UNION_RATIO = 2.0

DEBIAN_PACKAGES = {"povray": "povray", "time": GNU_TIME}  # package -> what it provides
PYTHON_PACKAGES = {"pillow": "PIL", "numpy": "numpy", "matplotlib": "matplotlib", "pyyaml": "yaml"}


class BenchError(Exception):
    """A failure that ends the benchmark with a message and a non-zero exit."""


def log(message: str) -> None:
    # Progress goes to stderr so that stdout carries only the results.
    print(message, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------
# Setup: packages and binaries
# --------------------------------------------------------------------------


def install_debian_packages() -> None:
    missing = [pkg for pkg, provides in DEBIAN_PACKAGES.items() if not shutil.which(provides)]
    if not missing:
        return
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    log(f"installing Debian packages: {' '.join(missing)}")
    # The package lists may be missing on a fresh machine; update first.
    for cmd in (["apt-get", "update"], ["apt-get", "install", "-y", *missing]):
        if subprocess.run(sudo + cmd, env=env).returncode != 0:
            raise BenchError(f"`{' '.join(sudo + cmd)}` failed")


def install_python_packages() -> None:
    missing = [pkg for pkg, module in PYTHON_PACKAGES.items() if importlib.util.find_spec(module) is None]
    if not missing:
        return
    log(f"installing Python packages: {' '.join(missing)}")
    # sys.executable: install into the interpreter that runs this script.
    cmd = [sys.executable, "-m", "pip", "install", "--quiet", *missing]
    if subprocess.run(cmd).returncode != 0:
        raise BenchError(f"`{' '.join(cmd)}` failed")
    importlib.invalidate_caches()


def check_tools() -> None:
    for tool in ("cargo", "povray", GNU_TIME):
        if not shutil.which(tool):
            raise BenchError(f"{tool} not found (run without --skip-install to install it)")
    for pkg, module in PYTHON_PACKAGES.items():
        if importlib.util.find_spec(module) is None:
            raise BenchError(f"Python module {module} not found (pip package {pkg})")


@dataclass
class Binaries:
    strahl: Path
    pov_twin: Path


def cargo_target_dir() -> Path:
    # Ask cargo rather than guess, so CARGO_TARGET_DIR and .cargo/config both count.
    result = subprocess.run(["cargo", "metadata", "--format-version", "1", "--no-deps"],
                            cwd=REPO, capture_output=True, text=True)
    if result.returncode != 0:
        raise BenchError(f"cargo metadata failed:\n{result.stderr.strip()}")
    return Path(json.loads(result.stdout)["target_directory"])


def build() -> Binaries:
    # The dist profile (one codegen unit, LTO): the fastest binary.
    log("building strahl and pov_twin (--profile dist)")
    cmd = ["cargo", "build", "--profile", "dist", "--bin", "strahl", "--example", "pov_twin"]
    if subprocess.run(cmd, cwd=REPO).returncode != 0:
        raise BenchError("cargo build failed")
    release = cargo_target_dir() / "dist"
    binaries = Binaries(strahl=release / "strahl", pov_twin=release / "examples" / "pov_twin")
    for path in (binaries.strahl, binaries.pov_twin):
        if not path.is_file():
            raise BenchError(f"the build did not produce {path}")
    return binaries


# --------------------------------------------------------------------------
# Scenes
# --------------------------------------------------------------------------


def sphere_count(scene: str) -> int | None:
    """N for a generated `spheres-N` scene, None for the repository scenes."""
    return int(scene.split("-", 1)[1]) if scene.startswith("spheres-") else None


SPHERE_MATERIALS = {
    "clay": "{ color: [0.8, 0.35, 0.25], diffuse: 0.85, specular: 0.3, shininess: 40 }",
    "chrome": "{ color: [0.6, 0.65, 0.7], diffuse: 0.5, specular: 0.8, shininess: 200, reflective: 0.3 }",
    "jade": "{ color: [0.2, 0.6, 0.4], diffuse: 0.8, specular: 0.5, shininess: 80 }",
}


def write_sphere_scene(n: int, path: Path) -> None:
    """N spheres resting on a plane, scattered over a square whose area grows
    with N, so the density (and the look) stays the same at every size."""
    rng = random.Random(n)  # a fixed seed per size: the same scene every run
    side = 2.0 * math.sqrt(n)
    half = side / 2.0
    names = list(SPHERE_MATERIALS)
    head = [
        f"# {n} random spheres on a plane, written by bench/run.py (seed {n}).",
        f"image: {{ width: {WIDTH}, height: {HEIGHT}, samples: {SAMPLES}, max_depth: 3 }}",
        "background: [0.55, 0.7, 0.9]",
        "camera:",
        f"  position: [0, {0.35 * side:.4f}, {-0.6 * side:.4f}]",
        "  look_at: [0, 0, 0]",
        "  fov: 50",
        "lights:",
        f"  - point: {{ position: [{-0.5 * side:.4f}, {side:.4f}, {-0.5 * side:.4f}], color: [0.85, 0.85, 0.8] }}",
        f"  - point: {{ position: [{0.6 * side:.4f}, {0.8 * side:.4f}, {-0.3 * side:.4f}], color: [0.3, 0.3, 0.35] }}",
        "materials:",
        "  ground: { color: [0.7, 0.7, 0.65], diffuse: 0.8, specular: 0.1, shininess: 20 }",
        *(f"  {name}: {spec}" for name, spec in SPHERE_MATERIALS.items()),
        "objects:",
        "  - plane: { normal: [0, 1, 0] }",
        "    material: ground",
    ]
    lines = head  # the spheres follow: one list, written at once
    for i in range(n):
        x = rng.uniform(-half, half)
        z = rng.uniform(-half, half)
        r = f"{rng.uniform(0.3, 1.0):.4f}"
        # The centre's height is the radius as written, so the sphere touches the plane exactly.
        lines.append(f"  - sphere: {{ center: [{x:.4f}, {r}, {z:.4f}], radius: {r} }}\n    material: {names[i % len(names)]}")
    path.write_text("\n".join(lines) + "\n")


def mesh_triangles(scene: str) -> int | None:
    """The triangle count of a generated `mesh-N` scene."""
    return int(scene.split("-", 1)[1]) if scene.startswith("mesh-") else None


def write_mesh_scene(triangles: int, path: Path) -> None:
    """A wavy terrain of about `triangles` triangles (a square grid, two per
    cell) written as OBJ beside the scene, shaded smooth, lit by two lights."""
    n = max(1, round(math.sqrt(triangles / 2)))
    obj = path.with_suffix(".obj")
    with obj.open("w") as f:
        f.write(f"# A {n}x{n} terrain grid, written by bench/run.py.\n")
        for j in range(n + 1):
            for i in range(n + 1):
                x, z = i / n * 20 - 10, j / n * 20 - 10
                y = 0.6 * math.sin(1.3 * x) * math.cos(1.1 * z) + 0.2 * math.sin(3.1 * x + 2.3 * z)
                f.write(f"v {x:.5f} {y:.5f} {z:.5f}\n")
        for j in range(n):
            for i in range(n):
                a = j * (n + 1) + i + 1
                b, c = a + 1, a + n + 1
                f.write(f"f {a} {c} {b}\nf {b} {c} {c + 1}\n")
    path.write_text("\n".join([
        f"# A terrain mesh of {2 * n * n} triangles, written by bench/run.py.",
        f"image: {{ width: {WIDTH}, height: {HEIGHT}, samples: {SAMPLES}, max_depth: 3 }}",
        "background: [0.55, 0.7, 0.9]",
        "camera: { position: [0, 6, -14], look_at: [0, 0, 0], fov: 50 }",
        "lights:",
        "  - point: { position: [-10, 12, -8], color: [0.9, 0.9, 0.85] }",
        "  - point: { position: [12, 8, -4], color: [0.3, 0.3, 0.35] }",
        "objects:",
        f"  - mesh: {{ file: {obj.name}, smooth: true }}",
        "    material: { color: [0.5, 0.7, 0.4], specular: 0.2, shininess: 30 }",
    ]) + "\n")


def write_csg_scene(scene: str, path: Path) -> None:
    """`cheese-*`: a slab minus CSG_SPHERES small spheres scattered through it
    and poking out of its faces; `union-*`: the union of as many spheres in a
    heap. The `-csg` scene is the CSG node, the `-group` scene the same shapes
    as plain objects (the slab and the spheres all drawn)."""
    rng = random.Random(CSG_SPHERES)
    kind, form = scene.split("-")
    spheres = []
    for _ in range(CSG_SPHERES):
        if kind == "cheese":
            c = (rng.uniform(-4.1, 4.1), rng.uniform(-0.1, 2.1), rng.uniform(-3.1, 3.1))
            r = rng.uniform(0.04, 0.12)
        else:
            c = (rng.gauss(0, 1.4), abs(rng.gauss(0, 0.9)), rng.gauss(0, 1.4))
            r = rng.uniform(0.1, 0.35)
        spheres.append(f"{{ sphere: {{ center: [{c[0]:.4f}, {c[1]:.4f}, {c[2]:.4f}], radius: {r:.4f} }} }}")
    head = [
        f"# {scene}: {CSG_SPHERES} spheres, written by bench/run.py (seed {CSG_SPHERES}).",
        f"image: {{ width: {CSG_SIZE[0]}, height: {CSG_SIZE[1]}, samples: {SAMPLES}, max_depth: 3 }}",
        "background: [0.55, 0.7, 0.9]",
        "camera: { position: [4, 7, -9], look_at: [0, 0.6, 0], fov: 50 }",
        "lights:",
        "  - point: { position: [-6, 12, -8], color: [0.85, 0.85, 0.8] }",
        "  - point: { position: [8, 6, -3], color: [0.3, 0.3, 0.35] }",
        "materials:",
        "  ground: { color: [0.7, 0.7, 0.65], diffuse: 0.8, specular: 0.1, shininess: 20 }",
        "  cheese: { color: [0.95, 0.8, 0.3], diffuse: 0.85, specular: 0.3, shininess: 40 }",
        "objects:",
        "  - plane: { normal: [0, 1, 0], point: [0, -0.5, 0] }",
        "    material: ground",
    ]
    slab = "{ box: { min: [-4, 0, -3], max: [4, 2, 3] } }"
    members = ([slab] if kind == "cheese" else []) + spheres
    if form == "csg":
        op = "difference" if kind == "cheese" else "union"
        body = [f"  - {op}:", *(f"      - {m}" for m in members), "    material: cheese"]
    else:
        body = ["  - group:", *(f"      - {m}" for m in members), "    material: cheese"]
    path.write_text("\n".join(head + body) + "\n")


def image_block_span(lines: list[str]) -> tuple[int, int]:
    """The line range [start, end) of the top-level `image:` entry, flow or block."""
    for start, line in enumerate(lines):
        if re.match(r"image\s*:", line):
            end = start + 1
            # A block mapping continues over indented lines (its comments
            # included) and blank ones; the next top-level key ends it.
            while end < len(lines) and (lines[end][:1] in (" ", "\t") or not lines[end].strip()):
                end += 1
            return start, end
    return -1, -1


def write_resized_copy(source: Path, path: Path) -> None:
    """A copy of a repository scene whose `image:` says 1280x720, 1 sample.

    pov_twin takes the camera's aspect ratio from the scene file, so the file
    must state the size we render at. The rest of the file is kept as written
    (a text edit, not a YAML round trip, which could retype values)."""
    import yaml

    text = source.read_text()
    image = (yaml.safe_load(text) or {}).get("image") or {}
    max_depth = image.get("max_depth", 5)
    # A twin that reads textures at the point (as POV-Ray does) keeps doing so.
    filters = "" if image.get("filter_textures", True) else ", filter_textures: false"
    new = f"image: {{ width: {WIDTH}, height: {HEIGHT}, samples: {SAMPLES}, max_depth: {max_depth}{filters} }}"
    lines = text.splitlines()
    start, end = image_block_span(lines)
    if start < 0:
        lines.insert(0, new)
    else:
        lines[start:end] = [new]
    path.write_text("\n".join(lines) + "\n")


def prepare_scene(scene: str, scene_dir: Path) -> Path:
    path = scene_dir / f"{scene}.yaml"
    n = sphere_count(scene)
    if n is not None:
        log(f"[{scene}] generating {n} spheres")
        write_sphere_scene(n, path)
    elif scene in CSG_SCENES:
        log(f"[{scene}] generating {CSG_SPHERES} spheres")
        write_csg_scene(scene, path)
    elif (t := mesh_triangles(scene)) is not None:
        log(f"[{scene}] generating a terrain of {t} triangles")
        write_mesh_scene(t, path)
    else:
        write_resized_copy(REPO_SCENES[scene], path)
    return path


def count_objects(bins: Binaries, scene_path: Path) -> int:
    """The number of shapes, as `strahl check` counts them (instances included);
    this also validates the scene before any timing."""
    result = subprocess.run([bins.strahl, "check", scene_path], capture_output=True, text=True)
    if result.returncode != 0:
        raise BenchError(f"strahl check {scene_path} failed:\n{result.stderr.strip()}")
    match = re.search(r"objects:\s*(\d+) shapes", result.stdout)
    if not match:
        raise BenchError(f"could not read the shape count from `strahl check`:\n{result.stdout}")
    return int(match.group(1))


def write_twin(bins: Binaries, scene_path: Path) -> Path:
    pov = scene_path.with_suffix(".pov")
    # stderr is not captured: pov_twin's warnings reach the user as they are.
    if subprocess.run([bins.pov_twin, scene_path, pov]).returncode != 0:
        raise BenchError(f"pov_twin failed on {scene_path}")
    return pov


# --------------------------------------------------------------------------
# Timed runs
# --------------------------------------------------------------------------


@dataclass
class Run:
    wall_s: float
    peak_kb: int
    stderr: str


def run_timed(cmd: list, log_stem: Path) -> Run:
    """Run `cmd` under GNU time; its stdout and stderr go to log files.

    GNU time writes to its own file (-o) so its line never mixes with the
    renderer's messages. The command runs in its own process group so that a
    timeout kills the renderer too, not only `time`."""
    time_file = log_stem.with_suffix(".time")
    out_file = log_stem.with_suffix(".stdout")
    err_file = log_stem.with_suffix(".stderr")
    full = [GNU_TIME, "-f", "%e %M", "-o", time_file, *cmd]
    with open(out_file, "w") as out, open(err_file, "w") as err:
        proc = subprocess.Popen(full, stdout=out, stderr=err, start_new_session=True)
        try:
            returncode = proc.wait(timeout=RENDER_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            raise BenchError(f"timed out after {RENDER_TIMEOUT_S} s: {' '.join(map(str, cmd))}") from None
    stderr = err_file.read_text(errors="replace")
    if returncode != 0:
        tail = "\n".join(stderr.strip().splitlines()[-15:])
        raise BenchError(f"exit status {returncode}: {' '.join(map(str, cmd))}\n{tail}\n(log: {err_file})")
    wall, peak = read_time_file(time_file)
    return Run(wall_s=wall, peak_kb=peak, stderr=stderr)


def read_time_file(path: Path) -> tuple[float, int]:
    """(wall seconds, peak RSS in KB) from GNU time's `%e %M` output. The
    numbers are on the last line: time puts notes such as "Command exited
    with non-zero status" before it."""
    lines = path.read_text().strip().splitlines()
    try:
        wall, peak = lines[-1].split()
        # %e has a resolution of 10 ms; never report 0, which would divide by zero.
        return max(float(wall), 0.01), int(peak)
    except (IndexError, ValueError):
        raise BenchError(f"cannot read GNU time's output in {path}") from None


STRAHL_LINE = re.compile(r"rendered (\d+)x(\d+) \((\d+) spp\) in ([\d.]+) s: (\d+) rays")


def strahl_rays(stderr: str) -> int:
    match = STRAHL_LINE.search(stderr)
    if not match:
        raise BenchError(f"strahl printed no closing line with a ray count:\n{stderr[-2000:]}")
    return int(match.group(5))


def strahl_cmd(bins: Binaries, scene: Path, image: Path, threads: int,
               size: tuple[int, int] | None = None) -> list:
    # No --quiet: the closing line carries the ray count.
    width, height = size or scene_size(scene.stem)
    return [bins.strahl, "render", scene, "-o", image, "--width", str(width), "--height", str(height),
            "--samples", str(SAMPLES), "--threads", str(threads)]


def povray_cmd(pov: Path, image: Path, threads: int) -> list:
    # POV-Ray wants each option's value glued to it: +Ifile, not "+I file".
    # -D: no display window, -A: no anti-aliasing (one ray per pixel, like strahl).
    width, height = scene_size(pov.stem)
    return ["povray", f"+I{pov}", f"+O{image}", f"+W{width}", f"+H{height}", "-D", "-A", f"+WT{threads}"]


@dataclass
class Series:
    """Repeated runs of one command."""

    runs: list[Run] = field(default_factory=list)

    @property
    def median_s(self) -> float:
        return statistics.median(r.wall_s for r in self.runs)

    @property
    def peak_kb(self) -> int:
        return max(r.peak_kb for r in self.runs)


def run_series(label: str, cmd: list, runs: int, log_dir: Path, stem: str) -> Series:
    series = Series()
    for i in range(1, runs + 1):
        run = run_timed(cmd, log_dir / f"{stem}-run{i}")
        log(f"{label} run {i}/{runs}: {run.wall_s:.2f} s, {run.peak_kb / 1024:.0f} MiB")
        series.runs.append(run)
    return series


# --------------------------------------------------------------------------
# Picture comparison
# --------------------------------------------------------------------------


def compare_images(strahl_png: Path, pov_png: Path, compare_dir: Path, scene: str) -> float:
    """The share of pixels (0..1) where any channel differs by more than 2 %.
    Writes a side-by-side picture (strahl left, POV-Ray right) and the
    difference amplified, so the differences can be seen."""
    import numpy as np
    from PIL import Image

    a = np.asarray(Image.open(strahl_png).convert("RGB"), dtype=np.int16)
    b = np.asarray(Image.open(pov_png).convert("RGB"), dtype=np.int16)
    if a.shape != b.shape:
        raise BenchError(f"{scene}: the pictures differ in size: {a.shape} and {b.shape}")
    diff = np.abs(a - b)
    share = float((diff.max(axis=2) > DIFF_THRESHOLD).mean())

    gap = np.full((a.shape[0], 8, 3), 255, dtype=np.uint8)
    side = np.concatenate([a.astype(np.uint8), gap, b.astype(np.uint8)], axis=1)
    Image.fromarray(side).save(compare_dir / f"{scene}-side-by-side.png")
    amplified = np.clip(diff * DIFF_AMPLIFY, 0, 255).astype(np.uint8)
    Image.fromarray(amplified).save(compare_dir / f"{scene}-diff.png")
    return share


# --------------------------------------------------------------------------
# One scene
# --------------------------------------------------------------------------


@dataclass
class SceneResult:
    scene: str
    objects: int
    spheres: int | None
    threads: int
    strahl: Series
    povray: Series
    rays: int
    diff_share: float
    # strahl's median times by thread count, for the efficiency measurement.
    strahl_by_threads: dict[int, float] = field(default_factory=dict)
    # strahl's median time at the full size, for scenes benchmarked smaller.
    strahl_full_s: float | None = None

    @property
    def speedup(self) -> float:
        return self.povray.median_s / self.strahl.median_s

    @property
    def mrays_per_core(self) -> float:
        return self.rays / (self.strahl.median_s * self.threads) / 1e6

    @property
    def primary_mrays_per_core(self) -> float:
        width, height = scene_size(self.scene)
        return width * height * SAMPLES / (self.strahl.median_s * self.threads) / 1e6

    @property
    def strahl_peak_bytes(self) -> int:
        return self.strahl.peak_kb * 1024

    @property
    def bytes_per_object(self) -> float:
        return self.strahl_peak_bytes / self.objects

    @property
    def efficiency(self) -> float | None:
        t = self.strahl_by_threads
        return t[1] / (2 * t[2]) if 1 in t and 2 in t else None


def bench_scene(scene: str, bins: Binaries, args: argparse.Namespace, dirs: dict[str, Path]) -> SceneResult:
    scene_path = prepare_scene(scene, dirs["scenes"])
    objects = count_objects(bins, scene_path)
    pov = write_twin(bins, scene_path)
    strahl_png = dirs["renders"] / f"{scene}-strahl.png"
    pov_png = dirs["renders"] / f"{scene}-povray.png"
    t = args.threads

    strahl = run_series(f"[{scene}] strahl", strahl_cmd(bins, scene_path, strahl_png, t), args.runs,
                        dirs["logs"], f"{scene}-strahl-t{t}")
    povray = run_series(f"[{scene}] POV-Ray", povray_cmd(pov, pov_png, t),
                        1 if scene in SLOW_TWINS else args.runs,
                        dirs["logs"], f"{scene}-povray-t{t}")
    # The ray count is the same on every run; any run's closing line will do.
    rays = strahl_rays(strahl.runs[-1].stderr)
    share = compare_images(strahl_png, pov_png, dirs["compare"], scene)

    result = SceneResult(scene, objects, sphere_count(scene), t, strahl, povray, rays, share)
    if scene in EFFICIENCY_SCENES:
        result.strahl_by_threads = efficiency_times(scene, scene_path, bins, args, dirs, strahl)
    if scene_size(scene) != (WIDTH, HEIGHT):
        image = dirs["renders"] / f"{scene}-strahl-full.png"
        full = run_series(f"[{scene}] strahl at {WIDTH}x{HEIGHT}",
                          strahl_cmd(bins, scene_path, image, t, (WIDTH, HEIGHT)), args.runs,
                          dirs["logs"], f"{scene}-strahl-full-t{t}")
        result.strahl_full_s = full.median_s
    return result


def efficiency_times(scene: str, scene_path: Path, bins: Binaries, args: argparse.Namespace,
                     dirs: dict[str, Path], main: Series) -> dict[int, float]:
    """strahl's median time on 1 and on 2 threads (reusing the main runs
    where they already used that many threads)."""
    times = {}
    for t in (1, 2):
        if t == args.threads:
            times[t] = main.median_s
            continue
        image = dirs["renders"] / f"{scene}-strahl-t{t}.png"  # kept apart from the compared picture
        series = run_series(f"[{scene}] strahl, {t} thread(s)", strahl_cmd(bins, scene_path, image, t),
                            args.runs, dirs["logs"], f"{scene}-strahl-t{t}")
        times[t] = series.median_s
    return times


# --------------------------------------------------------------------------
# The machine
# --------------------------------------------------------------------------


def cpu_times() -> tuple[int, int]:
    """(idle, total) jiffies over all cores, from the first line of /proc/stat."""
    values = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = values[3] + (values[4] if len(values) > 4 else 0)  # idle + iowait
    return idle, sum(values)


def busy_cores(seconds: float = 1.0) -> float:
    """How many cores other processes keep busy, sampled while we sleep.

    The load average would also count our own build a moment ago, so the CPU
    counters over a short quiet interval are the better witness."""
    idle0, total0 = cpu_times()
    time.sleep(seconds)
    idle1, total1 = cpu_times()
    busy_share = 1.0 - (idle1 - idle0) / max(total1 - total0, 1)
    return busy_share * (os.cpu_count() or 1)


def warn_if_busy() -> float:
    busy = busy_cores()
    if busy > 0.25:
        log(f"warning: other processes keep {busy:.1f} cores busy: the timings will be skewed")
    return busy


def machine_info() -> dict[str, str]:
    def first_line(cmd: list[str], pattern: str = "") -> str:
        try:
            result = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
        except OSError:
            return "unknown"
        # povray --version first complains about a missing user config file; skip such lines.
        lines = (result.stdout + result.stderr).splitlines()
        return next((line.strip() for line in lines if line.strip().startswith(pattern)), "unknown")

    cpu = "unknown"
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    commit = first_line(["git", "rev-parse", "--short", "HEAD"])
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO,
                           capture_output=True, text=True).stdout.strip()
    return {
        "nproc": first_line(["nproc"]),
        "cpu": cpu,
        "povray": first_line(["povray", "--version"], "POV-Ray"),
        "commit": commit + (" (with uncommitted changes)" if dirty else ""),
    }


# --------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------


TABLE_HEADER = ["scene", "objects", "strahl s", "POV-Ray s", "speed-up", "strahl Mrays/s/core",
                "strahl primary Mrays/s/core", "strahl peak MB", "bytes/object", "POV-Ray peak MB",
                "pixels differing >2% (%)"]


def table_row(r: SceneResult) -> list[str]:
    size = scene_size(r.scene)
    name = r.scene if size == (WIDTH, HEIGHT) else f"{r.scene} ({size[0]}x{size[1]})"
    if r.scene in SLOW_TWINS:
        name += ", POV-Ray run once"
    return [name, f"{r.objects}", f"{r.strahl.median_s:.2f}", f"{r.povray.median_s:.2f}",
            f"{r.speedup:.1f}x", f"{r.mrays_per_core:.2f}", f"{r.primary_mrays_per_core:.2f}",
            f"{r.strahl_peak_bytes / 1e6:.1f}", f"{r.bytes_per_object:.0f}",
            f"{r.povray.peak_kb * 1024 / 1e6:.1f}", f"{100 * r.diff_share:.3f}"]


def markdown_table(results: list[SceneResult]) -> str:
    rows = [TABLE_HEADER, ["---"] * len(TABLE_HEADER), *(table_row(r) for r in results)]
    return "\n".join("| " + " | ".join(row) + " |" for row in rows)


def verdict(ok: bool | None) -> str:
    return "n/a" if ok is None else ("PASS" if ok else "MISS")


def extra_lines(results: list[SceneResult]) -> list[str]:
    """The derived measurements, each against its target."""
    by_name = {r.scene: r for r in results}
    lines = []

    speedups = ", ".join(f"{r.scene} {r.speedup:.1f}x" for r in results)
    ok = all(r.speedup >= TARGET_SPEEDUP for r in results) if results else None
    lines.append(f"- speed-up over POV-Ray (target >= {TARGET_SPEEDUP:g}x on every scene): {speedups}: {verdict(ok)}")

    small, large = by_name.get("spheres-1000"), by_name.get("spheres-100000")
    if small and large:
        ratio = large.strahl.median_s / small.strahl.median_s
        pov_ratio = large.povray.median_s / small.povray.median_s
        lines.append(f"- scaling t(100k)/t(1k) (target < {TARGET_SCALING:g}): strahl {ratio:.2f}, "
                     f"POV-Ray {pov_ratio:.2f}: {verdict(ratio < TARGET_SCALING)}")
    else:
        lines.append(f"- scaling t(100k)/t(1k) (target < {TARGET_SCALING:g}): not measured "
                     "(needs spheres-1000 and spheres-100000): n/a")

    effs = [(r.scene, r.efficiency) for r in results if r.efficiency is not None]
    if effs:
        text = ", ".join(f"{s} {100 * e:.0f}%" for s, e in effs)
        ok = all(e >= TARGET_EFFICIENCY for _, e in effs)
        lines.append(f"- parallel efficiency 1 -> 2 threads, t1/(2 t2) (target >= {100 * TARGET_EFFICIENCY:.0f}%): "
                     f"{text}: {verdict(ok)}")
    else:
        lines.append("- parallel efficiency 1 -> 2 threads: not measured (needs seed or spheres-100000): n/a")

    spheres = [r for r in results if r.spheres]
    if spheres:
        per = ", ".join(f"{r.scene} {r.strahl_peak_bytes / r.spheres:.0f} B" for r in spheres)
        # The fixed part (program, frame buffer) dominates small scenes, so the
        # target is judged on the largest scene run; the slope between the
        # smallest and largest shows the cost of one more sphere.
        largest = max(spheres, key=lambda r: r.spheres)
        largest_per = largest.strahl_peak_bytes / largest.spheres
        text = f"- strahl peak memory per sphere (target < {TARGET_BYTES_PER_SPHERE:g} B, judged on {largest.scene}): {per}"
        smallest = min(spheres, key=lambda r: r.spheres)
        if smallest is not largest:
            slope = (largest.strahl_peak_bytes - smallest.strahl_peak_bytes) / (largest.spheres - smallest.spheres)
            text += f"; marginal {slope:.0f} B/sphere ({smallest.scene} to {largest.scene})"
        lines.append(f"{text}: {verdict(largest_per < TARGET_BYTES_PER_SPHERE)}")
    else:
        lines.append("- strahl peak memory per sphere: not measured (no sphere scene run): n/a")

    for kind, target in (("cheese", TARGET_CHEESE_RATIO), ("union", TARGET_UNION_RATIO)):
        csg, group = by_name.get(f"{kind}-csg"), by_name.get(f"{kind}-group")
        if csg and group:
            ratio = csg.strahl.median_s / group.strahl.median_s
            pov_ratio = csg.povray.median_s / group.povray.median_s
            full = csg.strahl_full_s / group.strahl_full_s
            lines.append(f"- {kind}: CSG / plain group of the same shapes (target <= {target:g}x): strahl "
                         f"{full:.2f}x at {WIDTH}x{HEIGHT} ({csg.strahl_full_s:.2f} s / {group.strahl_full_s:.2f} s), "
                         f"{ratio:.2f}x at {CSG_SIZE[0]}x{CSG_SIZE[1]}; POV-Ray {pov_ratio:.2f}x at "
                         f"{CSG_SIZE[0]}x{CSG_SIZE[1]}: {verdict(full <= target)}")
        else:
            lines.append(f"- {kind}: CSG / plain group: not measured (needs {kind}-csg and {kind}-group): n/a")

    seed = by_name.get("seed")
    if seed:
        lines.append(f"- seed primary rays per core (target >= {TARGET_SEED_PRIMARY_MRAYS:g} M/s/core): "
                     f"{seed.primary_mrays_per_core:.2f} M/s/core: "
                     f"{verdict(seed.primary_mrays_per_core >= TARGET_SEED_PRIMARY_MRAYS)}")
    else:
        lines.append("- seed primary rays per core: not measured: n/a")
    return lines


def machine_lines(info: dict[str, str], threads: int, runs: int, busy: float) -> list[str]:
    return [
        f"- machine: {info['nproc']} cores (nproc), {info['cpu']}; up to {busy:.1f} cores busy with other work before a scene",
        f"- versions: {info['povray']}; strahl at {info['commit']}",
        f"- settings: {WIDTH}x{HEIGHT}, {SAMPLES} sample per pixel, {threads} threads, "
        f"median of {runs} run(s), wall time end to end (GNU time)",
    ]


def write_csv(results: list[SceneResult], path: Path) -> None:
    fields = ["scene", "objects", "threads", "runs", "strahl_median_s", "povray_median_s", "speedup",
              "strahl_rays", "strahl_mrays_per_core", "strahl_primary_mrays_per_core", "strahl_peak_bytes",
              "strahl_bytes_per_object", "povray_peak_bytes", "diff_share_pct", "strahl_efficiency_1_to_2",
              "strahl_runs_s", "povray_runs_s"]
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(fields)
        for r in results:
            eff = r.efficiency
            writer.writerow([
                r.scene, r.objects, r.threads, len(r.strahl.runs), f"{r.strahl.median_s:.3f}",
                f"{r.povray.median_s:.3f}", f"{r.speedup:.3f}", r.rays, f"{r.mrays_per_core:.4f}",
                f"{r.primary_mrays_per_core:.4f}", r.strahl_peak_bytes, f"{r.bytes_per_object:.1f}",
                r.povray.peak_kb * 1024, f"{100 * r.diff_share:.4f}", "" if eff is None else f"{eff:.4f}",
                " ".join(f"{x.wall_s:.2f}" for x in r.strahl.runs),
                " ".join(f"{x.wall_s:.2f}" for x in r.povray.runs),
            ])


def plot_time_vs_objects(results: list[SceneResult], threads: int, path: Path) -> bool:
    spheres = sorted((r for r in results if r.spheres), key=lambda r: r.objects)
    if not spheres:
        return False
    import matplotlib

    matplotlib.use("Agg")  # no display needed
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    xs = [r.objects for r in spheres]
    ax.plot(xs, [r.strahl.median_s for r in spheres], "o-", label="strahl")
    ax.plot(xs, [r.povray.median_s for r in spheres], "s-", label="POV-Ray 3.7")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("objects (spheres + 1 plane)")
    ax.set_ylabel("wall time, end to end (s)")
    ax.set_title(f"Render time vs. object count ({WIDTH}x{HEIGHT}, {threads} threads)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------


def parse_args() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description="Benchmark strahl against POV-Ray 3.7.")
    parser.add_argument("--out", type=Path, default=REPO / "bench" / "out", help="output folder (default bench/out)")
    parser.add_argument("--runs", type=int, help="timed runs per renderer and scene (default 3, 1 with --quick)")
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1, help="threads for both renderers (default: all cores)")
    parser.add_argument("--scenes", help=f"comma-separated subset of: {','.join(ALL_SCENES)}")
    parser.add_argument("--quick", action="store_true", help="only seed, spheres-1000, spheres-10000 and sphereflake, 1 run")
    parser.add_argument("--skip-install", action="store_true", help="do not install missing packages")
    args = parser.parse_args()

    if args.runs is None:
        args.runs = 1 if args.quick else 3
    if args.runs < 1 or args.threads < 1:
        parser.error("--runs and --threads must be at least 1")
    scenes = QUICK_SCENES if args.quick else ALL_SCENES
    if args.scenes:
        wanted = [s.strip() for s in args.scenes.split(",") if s.strip()]
        unknown = [s for s in wanted if s not in ALL_SCENES]
        if unknown:
            parser.error(f"unknown scene(s): {', '.join(unknown)}; choose from {', '.join(ALL_SCENES)}")
        scenes = [s for s in scenes if s in wanted]  # keep the usual order
        if not scenes:
            parser.error("no scene left to run (--quick leaves out spheres-100000 and spheres-1000000)")
    args.scene_list = list(scenes)
    return args


def main() -> int:
    args = parse_args()
    out = args.out.resolve()
    dirs = {name: out / name for name in ("scenes", "renders", "logs", "compare")}
    for d in dirs.values():
        d.mkdir(parents=True, exist_ok=True)

    if not args.skip_install:
        install_debian_packages()
        install_python_packages()
    check_tools()
    bins = build()
    info = machine_info()

    results, busy = [], 0.0
    for scene in args.scene_list:
        # Checked before every scene: on a shared machine other work may start at any time.
        busy = max(busy, warn_if_busy())
        results.append(bench_scene(scene, bins, args, dirs))

    report = [
        f"# strahl vs. POV-Ray ({WIDTH}x{HEIGHT}, {SAMPLES} spp, {args.threads} threads)",
        "",
        *machine_lines(info, args.threads, args.runs, busy),
        "",
        markdown_table(results),
        "",
        *extra_lines(results),
    ]
    text = "\n".join(report) + "\n"
    print(text, end="")
    (out / "results.md").write_text(text)
    write_csv(results, out / "results.csv")
    plotted = plot_time_vs_objects(results, args.threads, out / "time_vs_objects.png")
    log(f"results in {out}" + ("" if plotted else " (no sphere scene, no plot)"))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BenchError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(1)
    except KeyboardInterrupt:
        sys.exit(130)
