#!/usr/bin/env python3
"""Writes the glTF assets of assets/gltf/ with the Python standard library alone:

- crate.glb: assets/models/crate.obj's cube as binary glTF, its `wood` sides with
  assets/textures/checker.png embedded in the binary chunk, its `paint` top and bottom
  a plain base colour (glTF's metallic-roughness stand-ins for crate.mtl's materials).
  Positions, normals and texture coordinates are the OBJ's, v flipped to glTF's
  top-left origin, so shadelab loads the same vertices from both files.
- showcase.gltf with showcase.bin and showcase-*.png: a node hierarchy (a rotated,
  translated `stage` whose children are scaled and moved), a normal-mapped tiled floor
  (base colour, metallic-roughness, normal and occlusion textures), an emissive panel
  (KHR_materials_emissive_strength), an alpha-masked double-sided leaf (8-bit indices), a
  cube without normals or indices, a point, a spot and a directional light
  (KHR_lights_punctual) and a perspective camera.
- plain-crate.gltf: the crate's cube, one primitive, one untextured material, its
  buffer a base64 `data:` URI: what today's renderer draws of a glTF material, for the
  test that renders it against the same scene written as OBJ + TOML.

Run from the repository root:  python3 scripts/make-gltf-assets.py
The output is committed; this program is its specification.
"""

import base64
import json
import math
import os
import struct
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "assets", "gltf")

FLOAT, UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT = 5126, 5121, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


def png(width, height, pixel):
    """An RGBA PNG whose texel (x, y) is pixel(x, y) -> (r, g, b, a) bytes."""
    rows = b"".join(
        b"\x00" + b"".join(bytes(pixel(x, y)) for x in range(width)) for y in range(height)
    )

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(rows, 9))
        + chunk(b"IEND", b"")
    )


class Builder:
    """One binary buffer and the buffer views and accessors into it."""

    def __init__(self):
        self.data = bytearray()
        self.views = []
        self.accessors = []

    def view(self, blob, target=None):
        while len(self.data) % 4:
            self.data.append(0)
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(blob)}
        if target:
            view["target"] = target
        self.data += blob
        self.views.append(view)
        return len(self.views) - 1

    def floats(self, rows, kind):
        width = len(rows[0])
        blob = b"".join(struct.pack("<%df" % width, *r) for r in rows)
        accessor = {
            "bufferView": self.view(blob, ARRAY_BUFFER),
            "componentType": FLOAT,
            "count": len(rows),
            "type": kind,
        }
        if kind == "VEC3":
            accessor["min"] = [min(r[i] for r in rows) for i in range(3)]
            accessor["max"] = [max(r[i] for r in rows) for i in range(3)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1

    def indices(self, values, component):
        fmt = {UNSIGNED_BYTE: "B", UNSIGNED_SHORT: "H", UNSIGNED_INT: "I"}[component]
        blob = struct.pack("<%d%s" % (len(values), fmt), *values)
        self.accessors.append(
            {
                "bufferView": self.view(blob, ELEMENT_ARRAY_BUFFER),
                "componentType": component,
                "count": len(values),
                "type": "SCALAR",
            }
        )
        return len(self.accessors) - 1


def read_crate():
    """crate.obj's corners, per material: (position, normal, uv with v flipped)."""
    positions, uvs, normals, parts, current = [], [], [], {}, None
    with open(os.path.join(ROOT, "assets", "models", "crate.obj")) as f:
        for line in f:
            words = line.split()
            if not words:
                continue
            if words[0] == "v":
                positions.append(tuple(float(x) for x in words[1:4]))
            elif words[0] == "vt":
                u, v = (float(x) for x in words[1:3])
                uvs.append((u, 1.0 - v))
            elif words[0] == "vn":
                normals.append(tuple(float(x) for x in words[1:4]))
            elif words[0] == "usemtl":
                current = words[1]
                parts.setdefault(current, [])
            elif words[0] == "f":
                for corner in words[1:4]:
                    p, t, n = (int(i) - 1 for i in corner.split("/"))
                    parts[current].append((positions[p], normals[n], uvs[t]))
    return parts


def indexed(corners):
    """Shared vertices and the indices into them, in the order corners come."""
    vertices, indices, seen = [], [], {}
    for c in corners:
        if c not in seen:
            seen[c] = len(vertices)
            vertices.append(c)
        indices.append(seen[c])
    return vertices, indices


def primitive(builder, corners, material, index_type=UNSIGNED_SHORT):
    vertices, indices = indexed(corners)
    return {
        "attributes": {
            "POSITION": builder.floats([v[0] for v in vertices], "VEC3"),
            "NORMAL": builder.floats([v[1] for v in vertices], "VEC3"),
            "TEXCOORD_0": builder.floats([v[2] for v in vertices], "VEC2"),
        },
        "indices": builder.indices(indices, index_type),
        "material": material,
    }


def write_glb(path, document, binary):
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary = bytes(binary) + b"\x00" * (-len(binary) % 4)
    length = 12 + 8 + len(text) + 8 + len(binary)
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, length))
        f.write(struct.pack("<I4s", len(text), b"JSON") + text)
        f.write(struct.pack("<I4s", len(binary), b"BIN\x00") + binary)


def write_json(path, document):
    with open(path, "w") as f:
        json.dump(document, f, indent=1)
        f.write("\n")


def asset():
    return {"version": "2.0", "generator": "shadelab scripts/make-gltf-assets.py"}


def crate_glb():
    parts = read_crate()
    builder = Builder()
    with open(os.path.join(ROOT, "assets", "textures", "checker.png"), "rb") as f:
        checker = builder.view(f.read())
    primitives = [
        primitive(builder, parts["wood"], 0),
        primitive(builder, parts["paint"], 1),
    ]
    document = {
        "asset": asset(),
        "scene": 0,
        "scenes": [{"name": "crate", "nodes": [0]}],
        "nodes": [{"name": "crate", "mesh": 0}],
        "meshes": [{"name": "crate", "primitives": primitives}],
        "materials": [
            {
                "name": "wood",
                "pbrMetallicRoughness": {
                    "baseColorFactor": [0.9, 0.9, 0.9, 1.0],
                    "baseColorTexture": {"index": 0},
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.6,
                },
            },
            {
                "name": "paint",
                "pbrMetallicRoughness": {
                    "baseColorFactor": [0.6, 0.15, 0.1, 1.0],
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.35,
                },
            },
        ],
        "textures": [{"sampler": 0, "source": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"name": "checker", "bufferView": checker, "mimeType": "image/png"}],
        "buffers": [{"byteLength": len(builder.data)}],
        "bufferViews": builder.views,
        "accessors": builder.accessors,
    }
    write_glb(os.path.join(OUT, "crate.glb"), document, builder.data)


def plain_crate():
    parts = read_crate()
    builder = Builder()
    prim = primitive(builder, parts["wood"] + parts["paint"], 0)
    document = {
        "asset": asset(),
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "crate", "mesh": 0}],
        "meshes": [{"name": "crate", "primitives": [prim]}],
        "materials": [
            {
                "name": "copper",
                "pbrMetallicRoughness": {
                    "baseColorFactor": [0.95, 0.64, 0.54, 1.0],
                    "metallicFactor": 1.0,
                    "roughnessFactor": 0.4,
                },
            }
        ],
        "buffers": [
            {
                "byteLength": len(builder.data),
                "uri": "data:application/octet-stream;base64,"
                + base64.b64encode(bytes(builder.data)).decode(),
            }
        ],
        "bufferViews": builder.views,
        "accessors": builder.accessors,
    }
    write_json(os.path.join(OUT, "plain-crate.gltf"), document)


def quad(size):
    """A square in the XZ plane facing +Y, u along +X, v along +Z (down the image)."""
    h = size / 2
    a = ((-h, 0.0, -h), (0.0, 1.0, 0.0), (0.0, 0.0))
    b = ((h, 0.0, -h), (0.0, 1.0, 0.0), (1.0, 0.0))
    c = ((h, 0.0, h), (0.0, 1.0, 0.0), (1.0, 1.0))
    d = ((-h, 0.0, h), (0.0, 1.0, 0.0), (0.0, 1.0))
    # Counter-clockwise seen from +Y.
    return [a, d, c, a, c, b]


def quaternion(axis, degrees):
    s = math.sin(math.radians(degrees) / 2)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(math.radians(degrees) / 2)]


def showcase():
    builder = Builder()
    floor = primitive(builder, quad(4.0), 0)
    panel = primitive(builder, quad(1.0), 1)
    leaf = primitive(builder, quad(1.0), 2, UNSIGNED_BYTE)
    # A cube without normals (glTF asks for flat ones) or indices.
    cube_corners = []
    for corner in read_crate()["paint"] + read_crate()["wood"]:
        cube_corners.append(corner[0])
    cube = {"attributes": {"POSITION": builder.floats(cube_corners, "VEC3")}, "material": 3}

    tilt = [0.3, 0.0, 1.0]
    length = math.sqrt(sum(c * c for c in tilt))
    tilted = tuple(round((0.5 + 0.5 * c / length) * 255) for c in tilt) + (255,)
    images = {
        "tiles": png(16, 16, lambda x, y: (200, 180, 150, 255) if (x // 4 + y // 4) % 2 else (70, 80, 95, 255)),
        "tilt": png(4, 4, lambda x, y: tilted),
        "metal-rough": png(4, 4, lambda x, y: (255, 128, 0, 255)),
        "occlusion": png(4, 4, lambda x, y: (200, 200, 200, 255)),
        "glow": png(8, 8, lambda x, y: (255, 32 * x, 32 * y, 255)),
        "leaf": png(
            16, 16,
            lambda x, y: (60, 160, 60, 255 if (x - 7.5) ** 2 + (y - 7.5) ** 2 < 49 else 0),
        ),
    }
    names = list(images)
    for name, data in images.items():
        with open(os.path.join(OUT, "showcase-%s.png" % name), "wb") as f:
            f.write(data)
    texture = {name: i for i, name in enumerate(names)}
    document = {
        "asset": asset(),
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "extensions": {
            "KHR_lights_punctual": {
                "lights": [
                    {"name": "bulb", "type": "point", "color": [1.0, 0.9, 0.8], "intensity": 20.0},
                    {
                        "name": "spot",
                        "type": "spot",
                        "intensity": 40.0,
                        "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5},
                    },
                    {"name": "sun", "type": "directional", "intensity": 2.0},
                ]
            }
        },
        "scene": 0,
        "scenes": [{"name": "showcase", "nodes": [0, 8]}],
        "nodes": [
            {
                "name": "stage",
                "translation": [0.0, -0.5, 0.0],
                "rotation": quaternion((0, 1, 0), 30),
                "children": [1, 2, 3, 4, 5, 6, 7],
            },
            {"name": "floor", "mesh": 0},
            {"name": "panel", "mesh": 1, "translation": [0.0, 0.75, -1.5], "rotation": quaternion((1, 0, 0), 90)},
            {"name": "leaf", "mesh": 2, "translation": [1.0, 0.5, 0.5], "scale": [1.0, 1.0, 0.5]},
            {
                "name": "cube",
                "mesh": 3,
                "matrix": [0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, -1.0, 0.25, 0.5, 1],
            },
            {"name": "bulb", "translation": [0.0, 2.0, 1.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {
                "name": "spot",
                "translation": [0.0, 3.0, 0.0],
                "rotation": quaternion((1, 0, 0), -90),
                "extensions": {"KHR_lights_punctual": {"light": 1}},
            },
            {
                "name": "sun",
                "rotation": quaternion((1, 0, 0), -45),
                "extensions": {"KHR_lights_punctual": {"light": 2}},
            },
            {
                "name": "camera",
                "camera": 0,
                "translation": [0.0, 1.5, 5.0],
                "rotation": quaternion((1, 0, 0), -15),
            },
        ],
        "cameras": [
            {"name": "view", "type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1, "zfar": 50.0}}
        ],
        "meshes": [
            {"name": "floor", "primitives": [floor]},
            {"name": "panel", "primitives": [panel]},
            {"name": "leaf", "primitives": [leaf]},
            {"name": "cube", "primitives": [cube]},
        ],
        "materials": [
            {
                "name": "tiles",
                "pbrMetallicRoughness": {
                    "baseColorTexture": {"index": texture["tiles"]},
                    "metallicRoughnessTexture": {"index": texture["metal-rough"]},
                    "metallicFactor": 0.2,
                    "roughnessFactor": 0.8,
                },
                "normalTexture": {"index": texture["tilt"], "scale": 0.8},
                "occlusionTexture": {"index": texture["occlusion"], "strength": 0.5},
            },
            {
                "name": "glow",
                "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.1, 0.1, 1.0]},
                "emissiveFactor": [1.0, 0.5, 0.25],
                "emissiveTexture": {"index": texture["glow"]},
                "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0}},
            },
            {
                "name": "leaf",
                "pbrMetallicRoughness": {"baseColorTexture": {"index": texture["leaf"]}, "metallicFactor": 0.0},
                "alphaMode": "MASK",
                "alphaCutoff": 0.4,
                "doubleSided": True,
            },
            {
                "name": "plastic",
                "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.3, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.3},
            },
        ],
        "textures": [{"sampler": 0, "source": i} for i in range(len(names))],
        "samplers": [{"magFilter": 9728, "minFilter": 9729, "wrapS": 33071, "wrapT": 33071}],
        "images": [{"name": name, "uri": "showcase-%s.png" % name} for name in names],
        "buffers": [{"byteLength": len(builder.data), "uri": "showcase.bin"}],
        "bufferViews": builder.views,
        "accessors": builder.accessors,
    }
    with open(os.path.join(OUT, "showcase.bin"), "wb") as f:
        f.write(builder.data)
    write_json(os.path.join(OUT, "showcase.gltf"), document)


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    crate_glb()
    plain_crate()
    showcase()
