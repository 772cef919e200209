"""Reads 8-bit RGB/RGBA non-interlaced PNG files (what headless Chromium's --screenshot writes) with the
standard library only, and counts pixels, so browser tests need no imaging package."""
import struct
import zlib


def read_png(path):
    """Returns (width, height, rows): rows[y] is a bytes object of width*3 RGB values."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG file")
    pos, idat, width, height, channels = 8, [], 0, 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (2, 6) or interlace != 0:
                raise ValueError(f"{path}: only 8-bit RGB/RGBA non-interlaced PNGs are read")
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    raw = zlib.decompress(b"".join(idat))
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        filt, line = raw[start], bytearray(raw[start + 1:start + 1 + stride])
        if filt == 1:
            for i in range(channels, stride):
                line[i] = (line[i] + line[i - channels]) & 0xFF
        elif filt == 2:
            line = bytearray((a + b) & 0xFF for a, b in zip(line, prev))
        elif filt == 3:
            for i in range(stride):
                left = line[i - channels] if i >= channels else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 0xFF
        elif filt == 4:
            for i in range(stride):
                a = line[i - channels] if i >= channels else 0
                b, c = prev[i], (prev[i - channels] if i >= channels else 0)
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 0xFF
        elif filt != 0:
            raise ValueError(f"{path}: bad filter {filt} in row {y}")
        prev = line
        rgb = line if channels == 3 else bytes(v for i, v in enumerate(line) if i % 4 != 3)
        rows.append(bytes(rgb))
    return width, height, rows


def pixels(rows, box):
    """The (r, g, b) pixels of box = (x0, y0, x1, y1), exclusive ends."""
    x0, y0, x1, y1 = box
    for y in range(y0, y1):
        row = rows[y]
        for x in range(x0, x1):
            yield row[3 * x], row[3 * x + 1], row[3 * x + 2]


def count_bright(rows, box, level):
    """Pixels in box with some channel above `level`."""
    return sum(1 for p in pixels(rows, box) if max(p) > level)


def count_different(rows_a, rows_b, box, threshold):
    """Pixels in box whose colours differ by more than `threshold` in some channel."""
    return sum(1 for a, b in zip(pixels(rows_a, box), pixels(rows_b, box))
               if max(abs(a[0] - b[0]), abs(a[1] - b[1]), abs(a[2] - b[2])) > threshold)
