#!/usr/bin/env python3
"""Writes level.tmj (with walls.tsj, sprites.tsx and an embedded floor
tileset), the Tiled form of level.txt: the same cells, heights, doors,
sprites and start, with the built-in textures as PNGs in tiles/ (written by
`raycast maze --write-textures tiles`). Both maps render identical frames.

The three tile layers show Tiled's three encodings: walls as CSV, floor as
base64 + zlib, ceiling as base64 + gzip. Run from this folder:
    python3 make_tiled.py
"""
import base64
import gzip
import json
import struct
import zlib
from pathlib import Path

HERE = Path(__file__).resolve().parent
TILE = 64  # pixels per cell in Tiled

# level.txt's legend, as tiles: character -> (image, properties).
WALLS = {
    "#": ("brick", {}),
    "M": ("moss", {}),
    "S": ("stone", {"height": 0.5}),
    "s": ("stone", {"height": 0.35}),
    "L": ("metal", {"height": 2.0}),
    "l": ("wood", {"height": 0.6}),
    "D": ("door", {"kind": "door"}),
    "T": ("wood", {"kind": "thin", "edge": "w"}),
    "<": ("metal", {"kind": "diagonal", "diagonal": "/"}),
    ">": ("metal", {"kind": "diagonal", "diagonal": "\\"}),
    "\\": ("wood", {"kind": "diagonal", "diagonal": "\\"}),
    "/": ("wood", {"kind": "diagonal", "diagonal": "/"}),
}
SPRITES = {"b": ("barrel", 0.6), "p": ("pillar", 1.0)}
HIGH_CEILING = {"L": 2.0}  # cells whose ceiling is not at 1


def tiled_properties(props):
    out = []
    for name, value in props.items():
        kind = "float" if isinstance(value, float) else "string"
        out.append({"name": name, "type": kind, "value": value})
    return out


def layer_bytes(gids):
    return b"".join(struct.pack("<I", g) for g in gids)


def main():
    text = (HERE / "level.txt").read_text().split("\n")
    rows = text[: text.index("---")]
    while rows and not rows[-1].strip():
        rows.pop()
    width, height = max(len(r) for r in rows), len(rows)
    cell = lambda i, j: rows[j][i] if i < len(rows[j]) else "."

    # walls.tsj: a collection of images, one tile a legend character.
    wall_keys = list(WALLS)
    walls_tsj = {
        "type": "tileset", "name": "walls", "tilewidth": TILE, "tileheight": TILE,
        "tilecount": len(wall_keys), "columns": 0, "version": "1.10", "tiledversion": "1.10.2",
        "tiles": [
            {"id": k, "image": f"tiles/{WALLS[c][0]}.png", "imagewidth": TILE, "imageheight": TILE,
             "properties": tiled_properties(WALLS[c][1])}
            for k, c in enumerate(wall_keys)
        ],
    }
    (HERE / "walls.tsj").write_text(json.dumps(walls_tsj, indent=1) + "\n")

    # sprites.tsx: the same kind of tileset in Tiled's XML form.
    sprite_keys = list(SPRITES)
    tiles_xml = "".join(
        f' <tile id="{k}">\n  <image source="tiles/{SPRITES[c][0]}.png" width="{TILE}" height="{TILE}"/>\n </tile>\n'
        for k, c in enumerate(sprite_keys))
    (HERE / "sprites.tsx").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<tileset version="1.10" tiledversion="1.10.2" name="sprites" tilewidth="{TILE}" tileheight="{TILE}" '
        f'tilecount="{len(sprite_keys)}" columns="0">\n <grid orientation="orthogonal" width="1" height="1"/>\n'
        + tiles_xml + "</tileset>\n")

    first_wall, first_sprite, first_flat = 1, 1 + len(wall_keys), 1 + len(wall_keys) + len(sprite_keys)
    flat_tiles = [("tiles", {}), ("plaster", {}), ("plaster", {"height": 2.0})]
    walls, floor, ceiling, objects = [], [], [], []
    for j in range(height):
        for i in range(width):
            c = cell(i, j)
            walls.append(first_wall + wall_keys.index(c) if c in WALLS else 0)
            floor.append(first_flat + 0)
            ceiling.append(first_flat + (2 if c in HIGH_CEILING else 1))
            if c in SPRITES:
                name, size = SPRITES[c]
                objects.append({
                    "id": len(objects) + 1, "name": "", "type": "sprite", "gid": first_sprite + sprite_keys.index(c),
                    "x": (i + 0.5) * TILE - TILE / 2, "y": (j + 0.5) * TILE + TILE / 2, "width": TILE, "height": TILE,
                    "rotation": 0, "visible": True,
                    "properties": tiled_properties({"size": float(size)}),
                })
    legend = text[text.index("---") + 1:]
    start = next(l.split("=", 1)[1] for l in legend if l.startswith("start="))
    sx, sy, heading = (float(v) for v in start.split(","))
    objects.insert(0, {"id": 100, "name": "player", "type": "start", "point": True, "x": sx * TILE, "y": sy * TILE,
                       "width": 0, "height": 0, "rotation": 0, "visible": True,
                       "properties": tiled_properties({"heading": heading})})
    fog = next(float(l.split("=", 1)[1]) for l in legend if l.startswith("fog="))

    def layer(lid, name, gids, encoding):
        out = {"id": lid, "name": name, "type": "tilelayer", "x": 0, "y": 0, "width": width, "height": height,
               "opacity": 1, "visible": True}
        if encoding == "csv":
            out.update(encoding="csv", data=gids)
        else:
            raw = layer_bytes(gids)
            packed = zlib.compress(raw, 9) if encoding == "zlib" else gzip.compress(raw, 9, mtime=0)
            out.update(encoding="base64", compression=encoding, data=base64.b64encode(packed).decode())
        return out

    tmj = {
        "type": "map", "version": "1.10", "tiledversion": "1.10.2", "orientation": "orthogonal",
        "renderorder": "right-down", "infinite": False, "width": width, "height": height,
        "tilewidth": TILE, "tileheight": TILE, "nextlayerid": 5, "nextobjectid": 101,
        "properties": tiled_properties({"fog": fog}),
        "tilesets": [
            {"firstgid": first_wall, "source": "walls.tsj"},
            {"firstgid": first_sprite, "source": "sprites.tsx"},
            {"firstgid": first_flat, "name": "floors", "tilewidth": TILE, "tileheight": TILE,
             "tilecount": len(flat_tiles), "columns": 0,
             "tiles": [{"id": k, "image": f"tiles/{n}.png", "imagewidth": TILE, "imageheight": TILE,
                        "properties": tiled_properties(p)} for k, (n, p) in enumerate(flat_tiles)]},
        ],
        "layers": [
            layer(1, "floor", floor, "zlib"),
            layer(2, "ceiling", ceiling, "gzip"),
            layer(3, "walls", walls, "csv"),
            {"id": 4, "name": "objects", "type": "objectgroup", "x": 0, "y": 0, "opacity": 1, "visible": True,
             "draworder": "topdown", "objects": objects},
        ],
    }
    (HERE / "level.tmj").write_text(json.dumps(tmj, indent=1) + "\n")


if __name__ == "__main__":
    main()
