#!/usr/bin/env python3
"""Writes heights16.png, the 16-bit grey picture the heightfield tests read
(run from tests/data/).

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

def main():
    rows = b"".join(
        b"\0" + b"".join(struct.pack(">H", level(i, j)) for i in range(WIDTH))
        for j in range(HEIGHT))
    header = struct.pack(">IIBBBBB", WIDTH, HEIGHT, 16, 0, 0, 0, 0)
    with open("heights16.png", "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
                + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))

main()
