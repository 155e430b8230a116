#!/usr/bin/env python3
"""Writes heights16.png, the 16-bit grey picture the heightfield tests read,
and terrain.png, the hills of the heightfield's golden image (run from
tests/data/).

Its 17 x 9 levels follow integer formulas the tests repeat, so every height
is known exactly: the top row climbs by single steps of 1/65535 from 0 to
16/65535 (an 8-bit picture could not tell them apart), and the rows below
form a dome, zero at the borders and 65535 at its peak in column 8, row 4.
"""
import struct, zlib

WIDTH, HEIGHT = 17, 9

def level(i, j):
    if j == 0:
        return i
    dome = i * (WIDTH - 1 - i) * j * (HEIGHT - 1 - j)
    return dome * 65535 // 1024

def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

def write_png16(name, width, height, level):
    rows = b"".join(
        b"\0" + b"".join(struct.pack(">H", level(i, j)) for i in range(width))
        for j in range(height))
    header = struct.pack(">IIBBBBB", width, height, 16, 0, 0, 0, 0)
    with open(name, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
                + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))

def hills(i, j, size=64):
    """Rolling hills from a few waves, scaled into 0..65535."""
    import math
    x, z = i / (size - 1), j / (size - 1)
    h = (0.5 + 0.25 * math.sin(6.0 * x + 1.0) * math.cos(5.0 * z)
         + 0.15 * math.sin(13.0 * x + 7.0 * z) + 0.08 * math.cos(23.0 * z - 3.0 * x))
    return round(65535 * min(1.0, max(0.0, h)))

def main():
    write_png16("heights16.png", WIDTH, HEIGHT, level)
    write_png16("terrain.png", 64, 64, hills)

main()
