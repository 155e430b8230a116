#!/usr/bin/env python3
"""What a frame of an animation costs beside a still, on bench/run.py's
scene of 100 000 spheres at 160 x 90, one sample per pixel, 2 threads.

Three sequences of --frames frames (default 8) are rendered end to end, each
--runs times (default 3), alternately with a still of the same scene:

- still:  the scene as bench/run.py writes it, `--frame 0` (one picture);
- camera: the same scene with its camera position keyed (a fly-by): its
  shapes do not move, so strahl compiles them once and puts each frame's
  camera in;
- sphere: the same scene with one sphere's position keyed: the scene is
  rebuilt for every frame (file decoded, graph built, BVH over the
  instances made), only model files and pictures being kept.

For each the median wall-clock time of the whole run and the time per frame
is printed, with the frames' cost over the still's. Run after `cargo build
--release`:

    python3 bench/frames.py [--strahl target/release/strahl] [--spheres 100000]
                            [--frames 8] [--runs 3] [--out bench/out/frames]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "bench"))
import run as bench_run  # noqa: E402  (the sphere scene's writer)


def keyed(text: str, kind: str, frames: int) -> str:
    """The scene with its camera or its first sphere keyed over the frames."""
    lines = text.splitlines()
    head = [f"animation: {{ frames: {frames}, fps: {frames} }}"]
    if kind == "camera":
        i = next(k for k, l in enumerate(lines) if l.startswith("  position:"))
        pos = lines[i].split("[", 1)[1].rstrip("]").split(",")
        x, y, z = (float(v) for v in pos)
        lines[i] = f"  position: {{ keys: [[0, [{x}, {y}, {z}]], [1, [{x + 0.1 * abs(z)}, {y}, {z}]]] }}"
    else:
        i = next(k for k, l in enumerate(lines) if l.startswith("  - sphere:"))
        lines[i] = "  - sphere: { radius: 1 }\n    transform: [{ translate: { keys: [[0, [0, 1, 0]], [1, [5, 1, 0]]] } }]"
    return "\n".join(head + lines) + "\n"


def timed(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--strahl", default=str(REPO / "target/release/strahl"))
    parser.add_argument("--spheres", type=int, default=100_000)
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--out", default=str(REPO / "bench/out/frames"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    still = out / "still.yaml"
    bench_run.write_sphere_scene(args.spheres, still)
    text = still.read_text()
    scenes = {"still": still}
    for kind in ("camera", "sphere"):
        path = out / f"{kind}.yaml"
        path.write_text(keyed(text, kind, args.frames))
        scenes[kind] = path
    common = ["--width", "160", "--height", "90", "--samples", "1", "--threads", "2", "--quiet"]
    cmds = {
        "still": [args.strahl, "render", str(still), "-o", str(out / "still.png"), *common],
    }
    for kind in ("camera", "sphere"):
        cmds[kind] = [args.strahl, "render", str(scenes[kind]), "-o", str(out / f"{kind}.####.png"),
                      "--frames", f"0..{args.frames - 1}", *common]
    times: dict[str, list[float]] = {k: [] for k in cmds}
    for _ in range(args.runs):
        for kind, cmd in cmds.items():
            times[kind].append(timed(cmd))
    base = statistics.median(times["still"])
    print(f"{args.spheres} spheres, 160x90, 1 spp, 2 threads, {args.frames} frames, "
          f"median of {args.runs} runs")
    print("| run | frames | wall (s) | per frame (s) | per frame / still |")
    print("|---|---|---|---|---|")
    for kind in cmds:
        n = 1 if kind == "still" else args.frames
        wall = statistics.median(times[kind])
        print(f"| {kind} | {n} | {wall:.3f} | {wall / n:.3f} | {wall / n / base:.2f} |")


if __name__ == "__main__":
    main()
