#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_png: tiny PNGs of every kind read_png takes
(bit depths 1..16, gray, gray+alpha, palette, RGB, RGBA, tRNS, interlaced)
and a few broken ones. Run once; the files are committed."""
import os
import struct
import sys
import zlib

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "fuzz_png")


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]


def png(width, height, depth, color, rows, extra=b"", interlace=0, pixel_bytes=3):
    ihdr = struct.pack(">IIBBBBB", width, height, depth, color, 0, 0, interlace)
    if interlace:  # Adam7 passes of whole-byte pixels
        raw = b""
        for x0, y0, dx, dy in ADAM7:
            for y in range(y0, height, dy):
                line = b"".join(rows[y][x * pixel_bytes:(x + 1) * pixel_bytes] for x in range(x0, width, dx))
                if line:
                    raw += b"\x00" + line
    else:
        raw = b"".join(b"\x00" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"IDAT", zlib.compress(raw)) +
            chunk(b"IEND", b""))


def main():
    os.makedirs(OUT, exist_ok=True)
    seeds = {
        "gray1_8x2.png": png(8, 2, 1, 0, [b"\xa5", b"\x5a"]),
        "gray4_2x2.png": png(2, 2, 4, 0, [b"\x0f", b"\xf0"]),
        "gray8_2x2.png": png(2, 2, 8, 0, [b"\x00\xff", b"\x80\x40"]),
        "gray16_1x1.png": png(1, 1, 16, 0, [b"\x12\x34"]),
        "graya8_1x2.png": png(1, 2, 8, 4, [b"\x10\x20", b"\x30\x40"]),
        "rgb8_2x1.png": png(2, 1, 8, 2, [b"\xff\x00\x00\x00\xff\x00"]),
        "rgb16_1x1_trns.png": png(1, 1, 16, 2, [b"\x00\x01\x00\x02\x00\x03"],
                                  chunk(b"tRNS", b"\x00\x01\x00\x02\x00\x03")),
        "rgba8_2x2.png": png(2, 2, 8, 6, [b"\x01\x02\x03\x04\x05\x06\x07\x08", b"\x09\x0a\x0b\x0c\x0d\x0e\x0f\x10"]),
        "palette2_3x1_trns.png": png(3, 1, 2, 3, [b"\x1b"], chunk(b"PLTE", b"\xff\x00\x00\x00\xff\x00\x00\x00\xff") +
                                     chunk(b"tRNS", b"\x80")),
        "interlaced_rgb8_5x5.png": png(5, 5, 8, 2, [bytes(range(i * 15, i * 15 + 15)) for i in range(5)],
                                       interlace=1),
    }
    good = seeds["rgb8_2x1.png"]
    seeds["bad_truncated.png"] = good[:-20]
    seeds["bad_crc.png"] = good[:30] + bytes([good[30] ^ 1]) + good[31:]
    seeds["bad_signature_only.png"] = good[:8]
    seeds["bad_huge_header.png"] = png(100000, 100000, 8, 0, [b"\x00"])
    seeds["bad_palette_index.png"] = png(2, 1, 8, 3, [b"\x00\x05"], chunk(b"PLTE", b"\x00\x00\x00"))
    for name, data in seeds.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    print(f"wrote {len(seeds)} seeds to {OUT}", file=sys.stderr)


if __name__ == "__main__":
    main()
