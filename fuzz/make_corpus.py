#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets: fuzz/corpus/<target>/.

Small valid inputs (a few hundred bytes) of every format and layout the
parsers read, plus a few near-misses, so that the fuzzers start deep inside
the parsers.  VTK and TetGen seeds are copies of datasets/samples (written
by VTK 9 and meshio); EXR seeds are written by `pray render` when the
binary is given:  python3 fuzz/make_corpus.py [build/pray]
"""
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")
SAMPLES = os.path.join(ROOT, "datasets", "samples")

CUBE_XYZ = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_S = [0, 1, 3, 2, 3, 4, 6, 5]
CUBE_TETS = [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)]


def put(target, name, data):
    folder = os.path.join(CORPUS, target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def off_seeds():
    lines = ["# unit cube", "OFF", "8 6"]
    lines += ["%g %g %g %g" % (p + (s,)) for p, s in zip(CUBE_XYZ, CUBE_S)]
    lines += ["%d %d %d %d" % t for t in CUBE_TETS]
    put("off", "cube.off", "\n".join(lines) + "\n")
    put("off", "tet_inline.off", "OFF 4 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 2 1 3 # flipped\n")
    # Three tetrahedra on the face (0, 1, 2): non-manifold.
    put("off", "nonmanifold.off",
        "6 3\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -1\n0.2 0.2 2\n0 1 2 3\n0 2 1 4\n0 1 2 5\n")
    put("off", "flat_crlf.off", "5 2\r\n0 0 0 1\r\n1 0 0 2\r\n0 1 0 3\r\n0 0 1 4\r\n1 1 0 5\r\n"
        "0 1 2 3\r\n0 1 2 4\r\n")


def vtk_seeds():
    for name in sorted(os.listdir(SAMPLES)):
        if name.endswith(".vtk"):
            shutil.copy(os.path.join(SAMPLES, name), os.path.join(CORPUS, "vtk", name))


def vtu_budget_seeds():
    """Inputs for the budgeted pass (entries.h): a block of 1 MiB of zeros
    in 1 KiB (inflation past the budget, which must be refused before it is
    allocated; no cells, so that the unbudgeted pass ends quickly) and
    4 KiB of <a/> elements (a tree the meter counts; one past the budget
    is fuzz_smoke's FuzzSmokeBudget test, too slow to mutate)."""
    points = 90000  # 1.08 MB of coordinates: past kAllocationReadEvery, so checked
    block = zlib.compress(bytes(points * 12), 9)
    header = struct.pack("<4Q", 1, points * 12, 0, len(block))
    xml = ('<VTKFile type="UnstructuredGrid" header_type="UInt64" '
           'compressor="vtkZLibDataCompressor"><UnstructuredGrid>'
           '<Piece NumberOfPoints="%d" NumberOfCells="0"><Points><DataArray type="Float32" '
           'NumberOfComponents="3" format="appended" offset="0"/></Points><Cells>'
           '<DataArray type="Int64" Name="connectivity" format="ascii"></DataArray>'
           '<DataArray type="Int64" Name="offsets" format="ascii"></DataArray>'
           '<DataArray type="UInt8" Name="types" format="ascii"></DataArray></Cells></Piece>'
           '</UnstructuredGrid><AppendedData encoding="raw">_' % points)
    put("vtu", "budget_inflation.vtu", xml.encode() + header + block +
        b"</AppendedData></VTKFile>\n")
    put("vtu", "budget_elements.vtu",
        '<VTKFile type="UnstructuredGrid">' + "<a/>" * 1024 + "</VTKFile>\n")


def vtu_seeds():
    """The .vtu files VTK 9 wrote, one per layout (datasets/samples)."""
    for name in sorted(os.listdir(SAMPLES)):
        if name.endswith(".vtu") and not name.startswith("vtk9_pieces"):
            shutil.copy(os.path.join(SAMPLES, name), os.path.join(CORPUS, "vtu", name))
    # A voxel and a hexahedron, 4.2 ASCII.
    pts = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1, 2)]
    text = "# vtk DataFile Version 4.2\nhexes\nASCII\nDATASET UNSTRUCTURED_GRID\n"
    text += "POINTS 12 float\n" + " ".join("%d %d %d" % p for p in pts) + "\n"
    text += "CELLS 2 18\n8 0 1 4 3 6 7 10 9\n8 1 2 4 5 7 8 10 11\nCELL_TYPES 2\n12\n11\n"
    text += "POINT_DATA 12\nSCALARS pressure double 1\nLOOKUP_TABLE default\n"
    text += " ".join(str(i) for i in range(12)) + "\n"
    put("vtk", "hex_voxel_42.vtk", text)


def tetgen_seeds():
    def pair(node, ele):
        return node + b"\0" + ele

    with open(os.path.join(SAMPLES, "meshio_tetgen.node"), "rb") as f:
        node = f.read()
    with open(os.path.join(SAMPLES, "meshio_tetgen.ele"), "rb") as f:
        ele = f.read()
    put("tetgen", "meshio.tetgen", pair(node, ele))
    put("tetgen", "one_based.tetgen", pair(
        b"5 3 2 1\n1 0 0 0 10 -1 1\n2 1 0 0 11 -1 1\n3 0 1 0 12 -1 0\n4 0 0 1 13 -1 1\n"
        b"5 1 1 1 14 -1 0\n", b"2 4 1\n1 1 2 3 4 7\n2 2 3 4 5 7\n"))
    put("tetgen", "ten_node.tetgen", pair(b"4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n",
                                          b"1 10\n0 0 1 2 3 9 9 9 9 9 9\n"))


def mesh_seeds():
    # fuzz/entries.cpp decode_raw_mesh: vertices - 1, flags, 3 bytes per vertex,
    # scalars, then cells (a byte with bit 0 clear: tetrahedron, set: hexahedron).
    coord = lambda v: bytes(int(2 * c) for c in v)  # lattice value b % 8 * 0.5
    cube = bytes([7, 3]) + b"".join(coord(p) for p in CUBE_XYZ) + bytes(CUBE_S)
    put("mesh", "cube_tets.bin", cube + b"".join(bytes([0]) + bytes(t) for t in CUBE_TETS))
    put("mesh", "cube_hex.bin", cube + bytes([1, 0, 1, 2, 3, 4, 5, 6, 7]))
    put("mesh", "nonmanifold.bin", bytes([5, 0]) + bytes([0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 2,
                                                         0, 0, 6, 1, 1, 4])
        + bytes([0, 0, 1, 2, 3, 0, 0, 2, 1, 4, 0, 0, 1, 2, 5]))


def tf_seeds():
    put("tf", "ramp.tf", "# s r g b a\n0 0 0 0 0\n\n0.5 1 0 0 2 # red\n1 1 1 1 4\n")
    put("tf", "bands.tf", "0 0.2 0.2 0.3 0.05\n0.238 0.2 0.2 0.3 0.05\n0.25 0.1 0.4 1 60\n"
        "0.262 0.2 0.2 0.3 0.05\n1 0.2 0.2 0.3 0.05\n")
    put("tf", "single.tf", "+5e-1 1 1 1 1e3\n")


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png(width, height, depth, colour, rows, extra=b""):
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" +
            png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, 0)) +
            extra + png_chunk(b"IDAT", zlib.compress(raw)) + png_chunk(b"IEND", b""))


def image_seeds(pray):
    put("image", "rgba8.png", png(2, 2, 8, 6, [bytes([255, 0, 0, 255, 0, 255, 0, 128])] * 2))
    put("image", "grey16.png", png(2, 1, 16, 0, [bytes([0, 0, 255, 255])]))
    put("image", "palette.png", png(2, 1, 8, 3, [bytes([0, 1])],
                                    png_chunk(b"PLTE", bytes([0, 0, 0, 255, 255, 255])) +
                                    png_chunk(b"tRNS", bytes([0]))))
    put("image", "p6.ppm", b"P6\n# comment\n2 1\n255\n" + bytes([255, 0, 0, 0, 0, 255]))
    put("image", "p6_16.ppm", b"P6 1 1 65535\n" + bytes([255, 255, 0, 0, 128, 0]))
    put("image", "p3.ppm", b"P3\n2 1 255\n255 0 0  0 0 255\n")
    put("image", "p5.pgm", b"P5 2 1 255\n" + bytes([0, 200]))
    if not pray:
        return
    with tempfile.TemporaryDirectory() as tmp:
        for name, args in (("cube_float.exr", []), ("cube_png.png", [])):
            out = os.path.join(tmp, name)
            subprocess.run([pray, "render", "--scene", "cube:2", "--backend", "cpu", "--size", "4",
                            "--quiet", "--out", out] + args, check=True)
            shutil.copy(out, os.path.join(CORPUS, "image", name))


def le(fmt, *v):
    return struct.pack("<" + fmt, *v)


def spans_seeds():
    # fuzz/entries.cpp spans: format byte (mod 3, bit 2: path cost), width - 1 and
    # height - 1 (little-endian pairs, mod 64), then host/cluster/span_codec.h's
    # layout: u32 span count, per span u32 offset, u32 count, count pixel records
    # (colour: 4 float32 | 4 half | 3 bytes; cost: u32 steps or f32 path; u8 status).
    def record(fmt, i):
        colour = {0: le("4f", 0.25 * i, 0.5, 0.75, 1.0), 1: le("4H", 0x3400, 0x3800, 0x3a00, 0x3c00),
                  2: bytes([10 * i, 20, 30])}[fmt % 3]
        cost = le("f", 1.5 * i) if fmt & 4 else le("I", 3 * i)
        return colour + cost + bytes([1])

    for fmt in (0, 1, 2, 4):
        body = le("I", 2)  # spans
        body += le("II", 1, 3) + b"".join(record(fmt, i) for i in range(3))
        body += le("II", 9, 1) + record(fmt, 7)
        put("spans", "fmt%d_4x4.bin" % fmt, bytes([fmt]) + le("HH", 3, 3) + body)
    put("spans", "empty_8x2.bin", bytes([0]) + le("HH", 7, 1) + le("I", 0))


def messages_seeds():
    # host/cluster/messages.cpp layouts, after a selector byte (0 plan, 1 result, 2 mesh).
    tile = lambda *t: le("4i", *t)
    plan = le("I", 0x4e4c5050) + le("i", 3) + bytes([0]) + le("3d", 10.0, 20.0, 0.0)
    plan += le("I", 2) + tile(0, 0, 8, 8) + tile(8, 0, 16, 8)
    plan += le("I", 2) + le("I", 1) + le("i", 0) + le("I", 1) + le("i", 1)
    plan += le("I", 3) + tile(0, 0, 16, 8) + le("4i", 1, 2, -1, -1) + le("i", -1)
    plan += tile(0, 0, 8, 8) + le("4i", -1, -1, -1, -1) + le("i", 0)
    plan += tile(8, 0, 16, 8) + le("4i", -1, -1, -1, -1) + le("i", 1)
    put("messages", "plan.bin", bytes([0]) + plan)
    result = le("I", 0x53455250) + le("ii", 3, 1) + le("5q", 100, 900, 0, 2, 10)
    result += le("4d", 0.5, 1.5, 7.0, 0.25) + le("I", 1)
    result += le("iii", 1, 0, 2) + le("3d", 64.0, 1.0, 7.0) + le("q", 900)
    result += le("I", 1) + le("d", 1.0) + le("I", 1) + le("II", 0, 1) + le("4f", 0, 0, 0, 1)
    result += le("I", 5) + bytes([1])
    put("messages", "result.bin", bytes([1]) + result)
    mesh = le("I", 0x48534d50) + le("I", 4) + b"cube" + le("I", 1) + b"s"
    mesh += le("6d", 0, 1, 0, 1, 0, 1) + le("3d", 0.87, 0.0, 1.0) + le("4q", 0, 0, 0, 0)
    mesh += le("Q", 4) + b"".join(le("4f", *v) for v in
                                  ((0, 0, 0, 0), (1, 0, 0, 0.3), (0, 1, 0, 0.6), (0, 0, 1, 1)))
    mesh += le("Q", 1) + le("8i", 0, -1, 1, -1, 2, -1, 3, -1)
    mesh += le("Q", 4) + le("4i", 0, 1, 2, 3)
    put("messages", "mesh.bin", bytes([2]) + mesh)


def main():
    for t in ("off", "vtk", "vtu", "tetgen", "mesh", "tf", "image", "spans", "messages"):
        os.makedirs(os.path.join(CORPUS, t), exist_ok=True)
    off_seeds()
    vtk_seeds()
    vtu_seeds()
    vtu_budget_seeds()
    tetgen_seeds()
    mesh_seeds()
    tf_seeds()
    image_seeds(sys.argv[1] if len(sys.argv) > 1 else None)
    spans_seeds()
    messages_seeds()


if __name__ == "__main__":
    main()
