#!/usr/bin/env python3
"""Reads an 8-bit RGB or RGBA PNG with the standard library alone (zlib) and prints, per colour
class, the pixel count and bounding box: `CLASS COUNT XMIN YMIN XMAX YMAX` (box -1 when empty).
Pixels are seen over white (transparent ones are white). Classes: red (r > 150, g < 50, b < 50: a fully covered red pixel), reddish (r exceeds g and b by more
than 15: red ink, hairlines included), bluish (likewise for blue), ink (any pixel that is not
near-white). Used by the tests to check what rsvg-convert drew.

Usage: png_colours.py FILE.png"""
import struct
import sys
import zlib


def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    pos, idat, header = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace != 0:
        sys.exit(f"{path}: only 8-bit RGB/RGBA non-interlaced PNGs are read here")
    channels = 4 if colour == 6 else 3
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        previous = line
    return width, height, channels, rows


def main(path):
    width, height, channels, rows = read_png(path)
    boxes = {name: [0, width, height, -1, -1] for name in ("red", "reddish", "bluish", "ink")}
    for y, line in enumerate(rows):
        for x in range(width):
            r, g, b = line[x * channels : x * channels + 3]
            if channels == 4:  # seen over white paper
                alpha = line[x * channels + 3]
                r, g, b = (255 - (255 - c) * alpha // 255 for c in (r, g, b))
            names = []
            if r > 150 and g < 50 and b < 50:
                names.append("red")
            if r - max(g, b) > 15:
                names.append("reddish")
            if b - max(r, g) > 15:
                names.append("bluish")
            if min(r, g, b) < 235:
                names.append("ink")
            for name in names:
                box = boxes[name]
                box[0] += 1
                box[1], box[2] = min(box[1], x), min(box[2], y)
                box[3], box[4] = max(box[3], x), max(box[4], y)
    print(f"size {width} {height}")
    for name, (count, x0, y0, x1, y1) in boxes.items():
        if count == 0:
            x0 = y0 = x1 = y1 = -1
        print(f"{name} {count} {x0} {y0} {x1} {y1}")


if __name__ == "__main__":
    main(sys.argv[1])
