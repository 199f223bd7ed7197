#!/usr/bin/env python3
"""Makes the real-cloud test fixtures from PCL's test data (standard library only).

    python3 tests/data/real/make_fixtures.py ../shared/data/real tests/data/real

- `mug_raw.pcd`: PCL's `table_scene_mug_stereo_textured.pcd` (640x480 organized, x y z rgba,
  binary_compressed), every 2nd row and column kept: 320x240 organized, NaN where the camera saw
  nothing, written binary_compressed the way PCL writes it, with the original's 3901 bytes of
  zero padding after the compressed block.
- `mug.pcd`, `mug.labels.json`, `mug.seg.json`: the same scene segmented with Open3D (x y z
  label), every 3rd point kept, binary_compressed; the labels and the answer key copied as they
  are.

LZF is reimplemented here (decoder and a greedy encoder, as liblzf's format defines it), so the
fixtures do not pass through secc's own codec.
"""

import json
import math
import shutil
import struct
import sys
from pathlib import Path


def lzf_decompress(data, size):
    out = bytearray()
    i = 0
    while i < len(data):
        ctrl = data[i]
        i += 1
        if ctrl < 32:
            out += data[i:i + ctrl + 1]
            i += ctrl + 1
        else:
            length = ctrl >> 5
            if length == 7:
                length += data[i]
                i += 1
            ref = len(out) - ((ctrl & 0x1F) << 8) - data[i] - 1
            i += 1
            for _ in range(length + 2):
                out.append(out[ref])
                ref += 1
    assert len(out) == size, (len(out), size)
    return bytes(out)


def lzf_compress(data):
    out = bytearray()
    literal = bytearray()
    table = {}
    i, n = 0, len(data)

    def flush():
        while literal:
            chunk = literal[:32]
            out.append(len(chunk) - 1)
            out.extend(chunk)
            del literal[:32]

    while i < n:
        if i + 2 < n:
            key = data[i:i + 3]
            ref = table.get(key)
            table[key] = i
            if ref is not None and i - ref - 1 < 8192:
                length = 3
                limit = min(264, n - i)
                while length < limit and data[ref + length] == data[i + length]:
                    length += 1
                flush()
                off = i - ref - 1
                l = length - 2
                if l < 7:
                    out.append((l << 5) | (off >> 8))
                else:
                    out.append((7 << 5) | (off >> 8))
                    out.append(l - 7)
                out.append(off & 0xFF)
                for j in range(i + 1, min(i + length, n - 2)):
                    table[data[j:j + 3]] = j
                i += length
                continue
        literal.append(data[i])
        i += 1
    flush()
    return bytes(out)


def read_pcd(path):
    raw = path.read_bytes()
    end = raw.index(b"\nDATA ") + 1
    end = raw.index(b"\n", end) + 1
    header = {}
    for line in raw[:end].decode().splitlines():
        if line and not line.startswith("#"):
            key, *values = line.split()
            header[key] = values
    fields = header["FIELDS"]
    sizes = [int(s) for s in header["SIZE"]]
    count = int(header["POINTS"][0])
    kind = header["DATA"][0]
    body = raw[end:]
    columns = {}
    if kind == "binary_compressed":
        packed, unpacked = struct.unpack("<II", body[:8])
        data = lzf_decompress(body[8:8 + packed], unpacked)
        offset = 0
        for name, size in zip(fields, sizes):
            columns[name] = [data[offset + k * size:offset + (k + 1) * size] for k in range(count)]
            offset += size * count
    elif kind == "binary":
        record = sum(sizes)
        offset = 0
        for name, size in zip(fields, sizes):
            columns[name] = [body[k * record + offset:k * record + offset + size] for k in range(count)]
            offset += size
    else:
        raise SystemExit(f"{path}: DATA {kind} not handled")
    return header, columns


def write_pcd(path, header, columns, width, height, padding):
    fields = header["FIELDS"]
    count = width * height
    text = "# .PCD v0.7 - Point Cloud Data file format\n"
    for key in ["VERSION", "FIELDS", "SIZE", "TYPE", "COUNT"]:
        text += f"{key} {' '.join(header[key])}\n"
    text += f"WIDTH {width}\nHEIGHT {height}\nVIEWPOINT {' '.join(header['VIEWPOINT'])}\n"
    text += f"POINTS {count}\nDATA binary_compressed\n"
    data = b"".join(b"".join(columns[name]) for name in fields)
    packed = lzf_compress(data)
    assert lzf_decompress(packed, len(data)) == data
    path.write_bytes(text.encode() + struct.pack("<II", len(packed), len(data)) + packed
                     + bytes(padding))
    print(f"{path}: {width}x{height}, {path.stat().st_size} bytes")


def main():
    source, target = Path(sys.argv[1]), Path(sys.argv[2])
    header, columns = read_pcd(source / "table_scene_mug_stereo_textured.pcd")
    width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
    keep = [r * width + c for r in range(0, height, 2) for c in range(0, width, 2)]
    picked = {name: [values[k] for k in keep] for name, values in columns.items()}
    write_pcd(target / "mug_raw.pcd", header, picked, width // 2, height // 2, 3901)

    header, columns = read_pcd(source / "mug.pcd")
    count = int(header["POINTS"][0])
    keep = list(range(0, count, 3))
    picked = {name: [values[k] for k in keep] for name, values in columns.items()}
    write_pcd(target / "mug.pcd", header, picked, len(keep), 1, 0)
    for name in ["mug.labels.json", "mug.seg.json"]:
        shutil.copyfile(source / name, target / name)


if __name__ == "__main__":
    main()
