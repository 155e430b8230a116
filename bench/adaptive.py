#!/usr/bin/env python3
"""How many fewer rays adaptive sampling needs for the quality of 16 fixed
samples per pixel, on scenes/seed.yaml at 320 x 240 on 2 threads.

- Reference: 256 fixed samples per pixel.
- Fixed: 16 samples per pixel; its error against the reference.
- Adaptive: at most 64 and at most 16 samples (--max), at least 4 (--min;
  several may be given), for thresholds from 0.2 down to 0.002, and 0 (a pixel
  stops only where its samples are all equal); for each the mean samples per
  pixel and the rays (all kinds, and camera rays) from the closing lines on
  stderr, its error, and how many pixels stopped at the minimum.
- Of the adaptive settings with an RMSE no larger than fixed 16's and no
  more pixels off by over 2% ("ok"), the one that traces the fewest rays;
  the headline compares its rays with fixed 16's (and says so if it needs
  more, or if none is ok). Fixed 16 and that setting are rendered --runs
  times in all, alternately, for their wall-clock medians (the machine's
  other load shows in these; the ray counts are exact and repeatable).

Every picture is written as .exr (linear 32-bit float) and read back by the
small reader below, so no 8-bit rounding enters the comparison: each is
clamped to [0, 1] and sRGB-encoded, as PNG writes it but without rounding
to 8 bits, and compared there (RMSE over all channels; a pixel is "off" when
any channel differs by more than 0.02 of full scale). The reader is checked
once against strahl's own .png of the fixed-16 picture (where Pillow is
installed). The error against the reference includes the reference's own
noise (about a sixteenth of fixed 16's variance).

"Stopped at min" counts the pixels whose adaptive value equals, bit for bit,
that of a render where every pixel takes exactly the minimum (a threshold of
1, which the error of two or more values in [0, 1] never exceeds): pixels
whose first samples agreed. "Missed" are those among them off by over 2% from the reference:
thin features (edges, highlights, reflections) that the first samples all
fell beside.

Run from anywhere, after `cargo build --release`:

    python3 bench/adaptive.py [--strahl target/release/strahl] [--out bench/out/adaptive]
                              [--min 4 [8 16]] [--max 64 16] [--runs 3]

It needs numpy (pip); Pillow only for the reader's check. With the defaults
it takes well under a minute on 2 cores (each further --min or --max adds
about 10 s); the table goes to stdout and to OUT/results.md, the pictures
stay in OUT.
"""

from __future__ import annotations

import argparse
import re
import statistics
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
SCENE = REPO / "scenes" / "seed.yaml"
WIDTH, HEIGHT = 320, 240
REFERENCE_SPP, FIXED_SPP = 256, 16
MAXIMA = (64, 16)
THRESHOLDS = (0.2, 0.1, 0.05, 0.03, 0.02, 0.01, 0.005, 0.002, 0.0)
OFF = 0.02  # of full scale, in any channel

CLOSING = re.compile(r"^rendered .*?: (\d+) rays ", re.M)
ADAPTIVE_SPP = re.compile(r"adaptive: ([\d.]+) of (\d+) spp")
KINDS = re.compile(r"^\s*rays: (\d+) camera .*?, (\d+) shadow .*?, (\d+) reflected .*?, (\d+) refracted", re.M)


# --- A reader for the .exr files strahl writes -----------------------------
# Scan lines, FLOAT or HALF channels, no / ZIPS / ZIP compression: what the
# exrs crate writes with Encoding::SMALL_LOSSLESS. Anything else is refused.

def _attributes(data: bytes, at: int) -> tuple[dict, int]:
    attrs = {}
    while data[at] != 0:
        name_end = data.index(b"\0", at)
        type_end = data.index(b"\0", name_end + 1)
        name, kind = data[at:name_end].decode(), data[name_end + 1:type_end].decode()
        (size,) = struct.unpack_from("<i", data, type_end + 1)
        value = data[type_end + 5:type_end + 5 + size]
        attrs[name] = (kind, value)
        at = type_end + 5 + size
    return attrs, at + 1


def _channels(value: bytes) -> list[tuple[str, int]]:
    channels, at = [], 0
    while value[at] != 0:
        end = value.index(b"\0", at)
        pixel_type, _linear, xs, ys = struct.unpack_from("<iB3xii", value, end + 1)
        if (xs, ys) != (1, 1):
            raise ValueError("subsampled EXR channels are not supported")
        channels.append((value[at:end].decode(), pixel_type))
        at = end + 17
    return channels


def _unzip(block: bytes, raw_size: int) -> bytes:
    if len(block) == raw_size:  # stored raw: compressing would not have shrunk it
        return block
    t = np.frombuffer(zlib.decompress(block), dtype=np.uint8)
    # Undo the predictor (a running sum of differences biased by 128) ...
    t = ((np.cumsum(t.astype(np.int64) - 128) + 128) % 256).astype(np.uint8)
    # ... then the split of even and odd bytes into two halves.
    out = np.empty_like(t)
    half = (len(t) + 1) // 2
    out[0::2], out[1::2] = t[:half], t[half:]
    return out.tobytes()


def read_exr(path: Path) -> np.ndarray:
    """The R, G, B channels of an .exr file as a float32 array (height, width, 3)."""
    data = path.read_bytes()
    magic, version = struct.unpack_from("<iI", data, 0)
    if magic != 20000630 or version & 0x1600:  # tiled, long names, deep or multipart
        raise ValueError(f"{path}: not a single-part scan-line EXR file")
    attrs, at = _attributes(data, 8)
    channels = _channels(attrs["channels"][1])
    compression = attrs["compression"][1][0]
    x0, y0, x1, y1 = struct.unpack("<iiii", attrs["dataWindow"][1])
    width, height = x1 - x0 + 1, y1 - y0 + 1
    lines = {0: 1, 2: 1, 3: 16}.get(compression)
    if lines is None:
        raise ValueError(f"{path}: EXR compression {compression} is not supported (pip install OpenEXR)")
    sizes = {1: 2, 2: 4}  # HALF, FLOAT
    if any(t not in sizes for _, t in channels):
        raise ValueError(f"{path}: only HALF and FLOAT channels are supported")
    chunks = (height + lines - 1) // lines
    offsets = struct.unpack_from(f"<{chunks}Q", data, at)
    planes = {name: np.empty((height, width), np.float32) for name, _ in channels}
    line_bytes = width * sum(sizes[t] for _, t in channels)
    for offset in offsets:
        y, size = struct.unpack_from("<ii", data, offset)
        n = min(lines, y1 + 1 - y)
        block = data[offset + 8:offset + 8 + size]
        raw = block if compression == 0 else _unzip(block, n * line_bytes)
        at_line = 0
        for row in range(n):
            for name, t in channels:
                count = width * sizes[t]
                values = np.frombuffer(raw, dtype="<f4" if t == 2 else "<f2", count=width,
                                       offset=at_line)
                planes[name][y - y0 + row] = values
                at_line += count
    return np.stack([planes["R"], planes["G"], planes["B"]], axis=-1)


# --- Measuring -------------------------------------------------------------

def to_display(linear: np.ndarray) -> np.ndarray:
    """Linear light, clamped to [0, 1], to sRGB values 0..1 (as PNG writes them, before rounding)."""
    c = np.clip(linear.astype(np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)


def render(strahl: Path, out: Path, samples: int, adaptive: float | None = None,
           minimum: int | None = None) -> dict:
    command = [str(strahl), "render", str(SCENE), "-o", str(out), "--width", str(WIDTH),
               "--height", str(HEIGHT), "--samples", str(samples), "--threads", "2"]
    if adaptive is not None:
        command += ["--adaptive", str(adaptive), "--adaptive-min", str(minimum)]
    start = time.perf_counter()
    result = subprocess.run(command, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if result.returncode != 0:
        sys.exit(f"strahl failed ({' '.join(command)}):\n{result.stderr}")
    total, kinds = CLOSING.search(result.stderr), KINDS.search(result.stderr)
    if total is None or kinds is None:
        sys.exit(f"no closing lines on stderr:\n{result.stderr}")
    spp = ADAPTIVE_SPP.search(result.stderr)
    camera, shadow, reflected, refracted = map(int, kinds.groups())
    return {"seconds": seconds, "rays": int(total.group(1)), "camera": camera, "shadow": shadow,
            "reflected": reflected, "refracted": refracted,
            "spp": float(spp.group(1)) if spp else float(samples)}


def check_reader(strahl: Path, exr: Path, folder: Path) -> str:
    """Compares read_exr's picture, encoded to 8 bits, with strahl's .png of it."""
    try:
        from PIL import Image
    except ImportError:
        return "EXR reader not checked (no Pillow)"
    png = folder / "fixed16.png"
    render(strahl, png, FIXED_SPP)
    ours = np.floor(to_display(read_exr(exr)) * 255 + 0.5).astype(np.int16)
    theirs = np.asarray(Image.open(png).convert("RGB"), dtype=np.int16)
    diff = np.abs(ours - theirs)
    if diff.max() > 1 or (diff > 0).mean() > 1e-3:
        sys.exit(f"the EXR reader disagrees with {png}: max {diff.max()}, {(diff > 0).mean():.2%} of values")
    return f"EXR reader checked against strahl's PNG: {(diff > 0).sum()} of {diff.size} 8-bit values differ by 1"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--strahl", type=Path, default=REPO / "target" / "release" / "strahl")
    parser.add_argument("--out", type=Path, default=REPO / "bench" / "out" / "adaptive")
    parser.add_argument("--min", type=int, nargs="+", default=[4],
                        help="adaptive minimum samples, one or more (default 4)")
    parser.add_argument("--max", type=int, nargs="+", default=list(MAXIMA),
                        help="adaptive maximum samples, one or more (default 64 16)")
    parser.add_argument("--runs", type=int, default=3, help="timing runs of fixed 16 and the chosen setting")
    args = parser.parse_args()
    strahl, folder = args.strahl.resolve(), args.out
    folder.mkdir(parents=True, exist_ok=True)

    print(f"reference: {REFERENCE_SPP} spp ...", file=sys.stderr)
    ref_stats = render(strahl, folder / "reference.exr", REFERENCE_SPP)
    reference = to_display(read_exr(folder / "reference.exr"))

    def measure(name: str, stats: dict, linear: np.ndarray, forced: np.ndarray | None) -> dict:
        diff = to_display(linear) - reference
        off = (np.abs(diff) > OFF).any(axis=-1)
        row = dict(stats, name=name, rmse=float(np.sqrt(np.mean(diff ** 2))), off=float(off.mean()))
        if forced is not None:
            stopped = (linear == forced).all(axis=-1)
            row["stopped"], row["missed"] = float(stopped.mean()), float((stopped & off).mean())
        return row

    rows = []
    fixed_stats = render(strahl, folder / "fixed16.exr", FIXED_SPP)
    fixed = measure(f"fixed {FIXED_SPP}", fixed_stats, read_exr(folder / "fixed16.exr"), None)
    fixed.update(threshold=None, max=FIXED_SPP, min=None)
    rows.append(fixed)
    checked = check_reader(strahl, folder / "fixed16.exr", folder)
    # Fewer fixed samples, for what adaptive's costs compare with.
    for spp in (4, 8):
        stats = render(strahl, folder / f"fixed{spp}.exr", spp)
        row = measure(f"fixed {spp}", stats, read_exr(folder / f"fixed{spp}.exr"), None)
        row.update(threshold=None, max=spp, min=spp)
        rows.append(row)

    for minimum in args.min:
        for maximum in args.max:
            if minimum >= maximum:  # fixed sampling by another name
                continue
            # Every pixel exactly `min` samples: what a pixel that stops at once shows.
            render(strahl, folder / f"min{minimum}-of{maximum}.exr", maximum, 1.0, minimum)
            forced = read_exr(folder / f"min{minimum}-of{maximum}.exr")
            for threshold in THRESHOLDS:
                print(f"adaptive: min {minimum}, max {maximum}, threshold {threshold} ...", file=sys.stderr)
                out = folder / f"adaptive-{minimum}-{maximum}-{threshold}.exr"
                stats = render(strahl, out, maximum, threshold, minimum)
                row = measure("adaptive", stats, read_exr(out), forced)
                row.update(threshold=threshold, max=maximum, min=minimum)
                rows.append(row)

    # A minimum equal to the maximum, or a threshold of 0 (every sample
    # everywhere), is fixed sampling by another name.
    adaptive = [r for r in rows[1:] if r["min"] < r["max"] and r["threshold"]]
    good = [r for r in adaptive if r["rmse"] <= fixed["rmse"] and r["off"] <= fixed["off"]]
    best = min(good, key=lambda r: r["rays"]) if good else None

    # Timing: fixed 16 and the chosen setting, alternately.
    times = {"fixed": [fixed["seconds"]], "best": [best["seconds"]] if best else []}
    for _ in range(args.runs - 1):
        times["fixed"].append(render(strahl, folder / "timing.exr", FIXED_SPP)["seconds"])
        if best:
            times["best"].append(render(strahl, folder / "timing.exr", best["max"], best["threshold"],
                                        best["min"])["seconds"])
    (folder / "timing.exr").unlink(missing_ok=True)

    lines = [f"# Adaptive sampling against {FIXED_SPP} fixed samples per pixel",
             "",
             f"scenes/seed.yaml at {WIDTH} x {HEIGHT}, 2 threads; errors in sRGB 0..1 against a "
             f"{REFERENCE_SPP}-spp reference (float EXR, {ref_stats['rays']:,} rays, "
             f"{ref_stats['seconds']:.2f} s); off: any channel more than {OFF:g} from it; "
             f"ok: RMSE and off no higher than fixed {FIXED_SPP}'s. {checked}.",
             "",
             "| setting | min | max | threshold | mean spp | rays | camera rays | rays vs fixed | RMSE | off > 2% "
             "| ok | stopped at min | missed at min | time (s) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|---:|---:|---:|"]
    for r in rows:
        stopped = f"{r['stopped']:.1%}" if "stopped" in r else "-"
        missed = f"{r['missed']:.2%}" if "missed" in r else "-"
        mark = " **(chosen)**" if r is best else ""
        ok = "-" if r is fixed or r["min"] >= r["max"] else (
            "yes" if r["rmse"] <= fixed["rmse"] and r["off"] <= fixed["off"] else "no")
        lines.append(
            f"| {r['name']}{mark} | {r['min'] or '-'} | {r['max']} "
            f"| {r['threshold'] if r['threshold'] is not None else '-'} "
            f"| {r['spp']:.2f} | {r['rays']:,} | {r['camera']:,} | {r['rays'] / fixed['rays']:.1%} "
            f"| {r['rmse']:.5f} | {r['off']:.2%} | {ok} "
            f"| {stopped} | {missed} | {r['seconds']:.2f} |")
    lines.append("")
    if best:
        saved = 1 - best["rays"] / fixed["rays"]
        fewer = f"{saved:.0%} fewer" if saved >= 0 else f"{-saved:.0%} more"
        lines.append(f"**adaptive {best['spp']:.2f} spp (threshold {best['threshold']}, max {best['max']}, "
                     f"min {best['min']}) "
                     f"reaches fixed-{FIXED_SPP} quality with {fewer} rays "
                     f"({best['rays']:,} vs {fixed['rays']:,}; camera rays {best['camera']:,} vs "
                     f"{fixed['camera']:,})**")
        lines.append("")
        tf, tb = statistics.median(times["fixed"]), statistics.median(times["best"])
        lines.append(f"Wall clock, median of {len(times['fixed'])}: fixed {FIXED_SPP} {tf:.3f} s "
                     f"({', '.join(f'{t:.3f}' for t in times['fixed'])}), chosen adaptive {tb:.3f} s "
                     f"({', '.join(f'{t:.3f}' for t in times['best'])}): "
                     f"{f'{1 - tb / tf:.0%} less' if tb <= tf else f'{tb / tf - 1:.0%} more'} time.")
    else:
        closest = min(adaptive, key=lambda r: r["rmse"])
        lines.append(f"**no adaptive setting tried reaches fixed-{FIXED_SPP} quality**; the closest: threshold "
                     f"{closest['threshold']}, max {closest['max']}, min {closest['min']}, RMSE {closest['rmse']:.5f} vs "
                     f"{fixed['rmse']:.5f}, off {closest['off']:.2%} vs {fixed['off']:.2%}")
        tf = statistics.median(times["fixed"])
        lines.append("")
        lines.append(f"Wall clock, fixed {FIXED_SPP}, median of {len(times['fixed'])}: {tf:.3f} s")
    # By the share of pixels visibly off alone (the measure POV-Ray twins are
    # compared by), which the few large errors of missed thin features do
    # not dominate as they do the RMSE.
    visible = [r for r in adaptive if r["off"] <= fixed["off"]]
    if visible:
        v = min(visible, key=lambda r: r["rays"])
        lines.append("")
        lines.append(f"**By pixels off > 2% alone: adaptive {v['spp']:.2f} spp (threshold {v['threshold']}, "
                     f"max {v['max']}, min {v['min']}) has {v['off']:.2%} against fixed {FIXED_SPP}'s "
                     f"{fixed['off']:.2%} with {1 - v['rays'] / fixed['rays']:.0%} fewer rays "
                     f"({v['rays']:,} vs {fixed['rays']:,}); its RMSE is {v['rmse']:.5f} against "
                     f"{fixed['rmse']:.5f}**")
    text = "\n".join(lines) + "\n"
    print(text)
    (folder / "results.md").write_text(text)


if __name__ == "__main__":
    main()
