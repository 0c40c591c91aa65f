"""Minimal OpenEXR reader (numpy + zlib) for pray's own output: scanline images with NONE,
RLE, ZIPS or ZIP compression and HALF/FLOAT channels.  Returns float32 RGBA (premultiplied, as pray
writes it), row 0 at the top.  Enough for tools/peers and tools/reproduce; not a general reader.
"""
import struct
import zlib

import numpy as np

_LINES = {0: 1, 1: 1, 2: 1, 3: 16}  # NO_COMPRESSION, RLE, ZIPS, ZIP
_TYPES = {1: np.dtype("<f2"), 2: np.dtype("<f4"), 0: np.dtype("<u4")}


def _undo_rle(raw):
    """OpenEXR's run lengths: a count byte c < 0 is -c literal bytes, else the next byte c + 1
    times."""
    out = bytearray()
    i = 0
    while i < len(raw):
        c = raw[i] - 256 if raw[i] > 127 else raw[i]
        if c < 0:
            out += raw[i + 1:i + 1 - c]
            i += 1 - c
        else:
            out += bytes([raw[i + 1]]) * (c + 1)
            i += 2
    return bytes(out)


def _undo_zip(raw, expected, rle=False):
    if len(raw) == expected:  # a chunk that did not compress is stored as is
        return raw
    unpacked = _undo_rle(raw) if rle else zlib.decompress(raw)
    t = np.frombuffer(unpacked, dtype=np.uint8).astype(np.int64)
    t[1:] -= 128  # predictor: out[i] = out[i-1] + t[i] - 128 (mod 256)
    t = (np.cumsum(t) % 256).astype(np.uint8)
    out = np.empty_like(t)
    half = (len(t) + 1) // 2  # bytes were split: even offsets first, then odd ones
    out[0::2] = t[:half]
    out[1::2] = t[half:]
    return out.tobytes()


def read_exr(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError(path + ": not an OpenEXR file")
    pos = 8
    header = {}
    while data[pos] != 0:
        end = data.index(b"\0", pos)
        name = data[pos:end].decode()
        pos = end + 1
        end = data.index(b"\0", pos)
        kind = data[pos:end].decode()
        pos = end + 1
        (size,) = struct.unpack_from("<i", data, pos)
        pos += 4
        header[name] = (kind, data[pos:pos + size])
        pos += size
    pos += 1
    channels = []
    blob = header["channels"][1]
    p = 0
    while blob[p] != 0:
        end = blob.index(b"\0", p)
        cname = blob[p:end].decode()
        p = end + 1
        ptype, _, _, _ = struct.unpack_from("<iBBBB", blob, p)[:4]
        p += 16
        channels.append((cname, ptype))
    compression = header["compression"][1][0]
    if compression not in _LINES:
        raise ValueError("%s: EXR compression %d not supported here" % (path, compression))
    xmin, ymin, xmax, ymax = struct.unpack("<iiii", header["dataWindow"][1])
    w, h = xmax - xmin + 1, ymax - ymin + 1
    lines = _LINES[compression]
    nchunks = (h + lines - 1) // lines
    offsets = struct.unpack_from("<%dQ" % nchunks, data, pos)
    planes = {c: np.zeros((h, w), dtype=np.float32) for c, _ in channels}
    row_bytes = sum(w * _TYPES[t].itemsize for _, t in channels)
    for off in offsets:
        y, size = struct.unpack_from("<ii", data, off)
        raw = data[off + 8:off + 8 + size]
        y0 = y - ymin
        n = min(lines, h - y0)
        expected = n * row_bytes
        buf = raw if compression == 0 else _undo_zip(raw, expected, rle=compression == 1)
        q = 0
        for r in range(n):
            for cname, t in channels:
                dt = _TYPES[t]
                planes[cname][y0 + r] = np.frombuffer(buf, dtype=dt, count=w, offset=q)
                q += w * dt.itemsize
    out = np.zeros((h, w, 4), dtype=np.float32)
    for k, c in enumerate("RGBA"):
        if c in planes:
            out[..., k] = planes[c]
    if "A" not in planes:
        out[..., 3] = 1.0
    return out
