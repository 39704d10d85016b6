#!/usr/bin/env python3
"""Writes the mesh reader test files: tests/data/ (one small mesh in every format and variant)
and tests/malformed/ (the corpus of broken files, one defect each).

Plain python3, no dependencies, deterministic: run it from anywhere and commit the output.
tests/io.rs holds the expected error of each malformed file (location and key phrase).

    python3 scripts/make_malformed.py
"""

import math
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests")
DATA = os.path.join(ROOT, "data")
BAD = os.path.join(ROOT, "malformed")

# The shared test mesh: a box 2.5 x 0.5 x 3 (every coordinate exact in binary and f32),
# six outward quads. Vertex order = order of first appearance in the fanned triangle list,
# so the welded STL numbers its vertices exactly like the indexed formats.
CORNERS = [
    (-1.25, 0.5, 3.0),
    (1.25, 0.5, 3.0),
    (1.25, 1.0, 3.0),
    (-1.25, 1.0, 3.0),
    (-1.25, 0.5, 6.0),
    (1.25, 0.5, 6.0),
    (1.25, 1.0, 6.0),
    (-1.25, 1.0, 6.0),
]
QUADS_RAW = [
    (0, 3, 2, 1),  # z = 3, facing -z
    (4, 5, 6, 7),  # z = 6
    (0, 1, 5, 4),  # y = 0.5
    (2, 3, 7, 6),  # y = 1
    (1, 2, 6, 5),  # x = 1.25
    (0, 4, 7, 3),  # x = -1.25
]


def renumber():
    order = []
    for q in QUADS_RAW:
        for v in (q[0], q[1], q[2], q[0], q[2], q[3]):
            if v not in order:
                order.append(v)
    new = {old: i for i, old in enumerate(order)}
    verts = [CORNERS[o] for o in order]
    quads = [tuple(new[v] for v in q) for q in QUADS_RAW]
    return verts, quads


VERTS, QUADS = renumber()
TRIS = [t for q in QUADS for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def fmt(x):
    return repr(float(x))


def write(folder, name, content):
    os.makedirs(folder, exist_ok=True)
    if isinstance(content, str):
        content = content.encode("utf-8")
    with open(os.path.join(folder, name), "wb") as f:
        f.write(content)


# ---------------------------------------------------------------------------------- STL


def stl_ascii(tris=TRIS, verts=VERTS, name="box"):
    out = [f"solid {name}"]
    for t in tris:
        out.append("  facet normal 0 0 0")
        out.append("    outer loop")
        for v in t:
            out.append("      vertex " + " ".join(fmt(c) for c in verts[v]))
        out.append("    endloop")
        out.append("  endfacet")
    out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def stl_binary(tris=TRIS, verts=VERTS, header=b"binary box", count=None):
    b = header.ljust(80, b"\0")[:80]
    b += struct.pack("<I", len(tris) if count is None else count)
    for t in tris:
        b += struct.pack("<3f", 0, 0, 0)
        for v in t:
            b += struct.pack("<3f", *verts[v])
        b += b"\0\0"
    return b


# ---------------------------------------------------------------------------------- PLY


def ply_ascii(extra_vertex_prop=True):
    h = ["ply", "format ascii 1.0", "comment the test box", f"element vertex {len(VERTS)}",
         "property float x", "property float y", "property float z"]
    if extra_vertex_prop:
        h.append("property uchar red")
    h += [f"element face {len(QUADS)}", "property list uchar int vertex_indices", "end_header"]
    body = []
    for i, v in enumerate(VERTS):
        body.append(" ".join(fmt(c) for c in v) + (f" {i * 10}" if extra_vertex_prop else ""))
    for q in QUADS:
        body.append("4 " + " ".join(str(i) for i in q))
    return "\n".join(h + body) + "\n"


def ply_binary(endian, coord="float", count="uchar", index="int", name="vertex_indices",
               extra=True):
    e = "<" if endian == "little" else ">"
    codes = {"float": "f", "double": "d", "uchar": "B", "char": "b", "ushort": "H",
             "short": "h", "int": "i", "uint": "I"}
    h = ["ply", f"format binary_{endian}_endian 1.0", f"element vertex {len(VERTS)}",
         f"property {coord} x", f"property {coord} y", f"property {coord} z"]
    if extra:
        h += ["property uchar red", "property list uchar float junk"]
    h += [f"element face {len(QUADS)}", f"property list {count} {index} {name}"]
    if extra:
        h.append("property int flags")
    h += ["element edge 1", "property int vertex1", "property int vertex2", "end_header"]
    b = ("\n".join(h) + "\n").encode()
    for i, v in enumerate(VERTS):
        b += struct.pack(e + "3" + codes[coord], *v)
        if extra:
            b += struct.pack(e + "B", i) + struct.pack(e + "B", 2) + struct.pack(e + "2f", 1, 2)
    for q in QUADS:
        b += struct.pack(e + codes[count], 4) + struct.pack(e + "4" + codes[index], *q)
        if extra:
            b += struct.pack(e + "i", 7)
    b += struct.pack(e + "2i", 0, 1)
    return b


# ---------------------------------------------------------------------------------- OBJ


def obj():
    out = ["# the test box", "mtllib box.mtl", "o box", "g sides"]
    for v in VERTS:
        out.append("v " + " ".join(fmt(c) for c in v))
    out += ["vt 0 0", "vt 1 0", "vt 1 1", "vn 0 0 1", "s off", "usemtl steel"]
    for k, q in enumerate(QUADS):
        if k == 0:
            out.append("f " + " ".join(f"{i + 1}/{1 + (j % 3)}/1" for j, i in enumerate(q)))
        elif k == 1:
            out.append("f " + " ".join(f"{i + 1}//1" for i in q) + "  # a comment")
        elif k == 2:
            # Negative (relative) indices: -1 is the last vertex defined so far.
            out.append("f " + " ".join(str(i - len(VERTS)) for i in q))
        else:
            out.append("f " + " ".join(str(i + 1) for i in q))
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------- OFF


def off(variant="OFF"):
    out = [f"{variant}", "# the test box", f"{len(VERTS)} {len(QUADS)} 12"]
    for v in VERTS:
        line = " ".join(fmt(c) for c in v)
        if "N" in variant:
            line += " 0 0 1"
        if "C" in variant:
            line += " 0.5 0.5 0.5 1"
        out.append(line)
    for q in QUADS:
        out.append("4 " + " ".join(str(i) for i in q) + " 255 0 0")
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------- Nastran

IDS = [1001, 17, 2, 99999, 5, 640, 33, 8]  # arbitrary GRID ids, one per vertex in order


def nas_real(x, style):
    """A coordinate in one of Nastran's real spellings."""
    if x == 0:
        return "0."
    e = int(math.floor(math.log10(abs(x))))
    m = x / 10 ** e
    m_text = repr(m) if m != int(m) else f"{int(m)}."
    if style == "implicit":
        return f"{m_text}{'+' if e >= 0 else '-'}{abs(e)}"  # 1.25+0, 5.-1
    if style == "d":
        return f"{m_text}D{e:+d}"
    return repr(float(x))


def f8(s):
    s = str(s)
    assert len(s) <= 8, s
    return s.rjust(8)


def f16(s):
    s = str(s)
    assert len(s) <= 16, s
    return s.rjust(16)


def nastran_small():
    out = ["$ CATIA-style small-field bulk data", "SOL 101", "CEND", "TITLE = box",
           "BEGIN BULK", "$ grid points"]
    for i, v in enumerate(VERTS):
        out.append("GRID    " + f8(IDS[i]) + f8("") + "".join(f8(nas_real(c, "implicit"))
                                                          for c in v))
    out.append("PSHELL         1       1     1.0       1")
    out.append("MAT1           1 210000.             0.3")
    for k, q in enumerate(QUADS):
        g = [IDS[i] for i in q]
        if k % 2 == 0:
            out.append("CQUAD4  " + f8(k + 1) + f8(1) + "".join(f8(x) for x in g))
        else:
            # As two CTRIA3, split the same way as a CQUAD4.
            out.append("CTRIA3  " + f8(100 + k) + f8(1) + "".join(f8(x) for x in g[:3]))
            out.append("CTRIA3  " + f8(200 + k) + f8(1) + "".join(f8(x) for x in (g[0], g[2], g[3])))
    out.append("ENDDATA")
    return "\n".join(out) + "\n"


def nastran_large():
    out = ["$ large-field bulk data, no BEGIN BULK"]
    for i, v in enumerate(VERTS):
        out.append("GRID*   " + f16(IDS[i]) + f16("0") + f16(nas_real(v[0], "d"))
                   + f16(nas_real(v[1], "plain")) + f"*G{i}".ljust(8))
        out.append(f"*G{i}".ljust(8) + f16(nas_real(v[2], "implicit")) + f16(""))
    for k, q in enumerate(QUADS):
        g = [IDS[i] for i in q]
        # A CQUAD4 with a continuation line (blank-name) carrying thickness fields.
        out.append("CQUAD4  " + f8(k + 1) + f8(1) + "".join(f8(x) for x in g) + f8("") + "+Q" + str(k))
        out.append("+Q" + str(k).ljust(6) + f8("") + f8("") + f8("1.0") + f8("1.0"))
    return "\n".join(out) + "\n"


def nastran_free():
    out = ["$ free-field bulk data", "BEGIN BULK"]
    for i, v in enumerate(VERTS):
        if i % 2 == 0:
            out.append(f"GRID,{IDS[i]},," + ",".join(nas_real(c, "implicit") for c in v))
        else:
            # Free-field large: four fields a line, continuation marked '*'.
            out.append(f"GRID*,{IDS[i]},0,{nas_real(v[0], 'plain')},{nas_real(v[1], 'd')}")
            out.append(f"*,{nas_real(v[2], 'plain')}")
    # Elements before some of their points are fine: bulk data is unordered; but the vertex
    # numbering follows GRID order, so elements are placed after them here anyway.
    for k, q in enumerate(QUADS):
        g = [IDS[i] for i in q]
        out.append(f"cquad4,{k + 1},1," + ",".join(str(x) for x in g) + "  $ lower case")
    out.append("ENDDATA")
    out.append("GRID,1,,9.,9.,9.")  # after ENDDATA: ignored
    return "\n".join(out) + "\n"


def nastran_elements_first():
    """Elements before the GRID cards, tab-separated small field."""
    out = ["BEGIN BULK"]
    for k, q in enumerate(QUADS):
        g = [IDS[i] for i in q]
        out.append("CQUAD4\t" + "\t".join(str(x) for x in [k + 1, 1] + g))
    for i, v in enumerate(VERTS):
        out.append("GRID\t" + str(IDS[i]) + "\t\t" + "\t".join(nas_real(c, "plain") for c in v))
    out.append("ENDDATA")
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------- more
# Inputs other readers or the formats' specifications accept (issue 11, item 5).


def utf16(text, endian):
    """`text` as UTF-16 with its byte-order mark."""
    return (b"\xff\xfe" if endian == "little" else b"\xfe\xff") + text.encode(
        "utf-16-le" if endian == "little" else "utf-16-be")


def obj_continued_unknown():
    """The box with backslash continuations, statements we do not use, and a Latin-1 name."""
    out = ["# the test box, continued lines", "mtllib box.mtl", "o box"]
    for i, v in enumerate(VERTS):
        c = [fmt(x) for x in v]
        if i % 3 == 0:
            out.append(f"v {c[0]} \\")
            out.append(f"  {c[1]} {c[2]}")
        else:
            out.append("v " + " ".join(c))
    out.append("vw 1 0.5")
    out.append("usemtl_name_only_here")  # an exporter's own keyword, no arguments
    for k, q in enumerate(QUADS):
        if k == 1:
            out.append("f " + " ".join(str(i + 1) for i in q[:2]) + " \\")
            out.append("  " + " ".join(str(i + 1) for i in q[2:]))
        else:
            out.append("f " + " ".join(str(i + 1) for i in q))
        if k == 2:
            out.append("t crease 2/1 1 2 3.0")
    out.append("t crease 2/1 2 3 1.0")
    return "\n".join(out).encode() + b"\nusemtl m\xe9tal\n"


def ply_tristrips(binary=False):
    """The box as two triangle strips (-1 restarts), one joined by degenerate triangles."""
    # Quad (a, b, c, d), fanned (a b c) (a c d), is the strip b c a d. Quads 0-2 are joined
    # by repeating the last corner of one and the first of the next (two degenerate
    # triangles, and one more to keep the parity); quads 3-5 are separate strips.
    strip_a = []
    for k, q in enumerate(QUADS[:3]):
        s = [q[1], q[2], q[0], q[3]]
        if strip_a:
            strip_a += [strip_a[-1], s[0]]
            if len(strip_a) % 2 == 1:
                strip_a.append(s[0])
        strip_a += s
    strip_b = []
    for q in QUADS[3:]:
        if strip_b:
            strip_b.append(-1)
        strip_b += [q[1], q[2], q[0], q[3]]
    strips = [strip_a, strip_b]
    h = ["ply", "format " + ("binary_little_endian" if binary else "ascii") + " 1.0",
         f"element vertex {len(VERTS)}", "property float x", "property float y",
         "property float z", f"element tristrips {len(strips)}",
         "property list int int vertex_indices", "end_header"]
    if not binary:
        body = [" ".join(fmt(c) for c in v) for v in VERTS]
        body += [f"{len(s)} " + " ".join(str(i) for i in s) for s in strips]
        return "\n".join(h + body) + "\n"
    b = ("\n".join(h) + "\n").encode()
    for v in VERTS:
        b += struct.pack("<3f", *v)
    for s in strips:
        b += struct.pack("<i", len(s)) + struct.pack(f"<{len(s)}i", *s)
    return b


def off_free_format():
    """The box as free-format OFF: records over several lines, several on one line."""
    out = ["OFF # free format", f"{len(VERTS)}", f"{len(QUADS)} 12"]
    flat = [fmt(c) for v in VERTS for c in v]
    # Two vertices and a half a line, the rest on the next: records cross lines.
    for k in range(0, len(flat), 7):
        out.append(" ".join(flat[k:k + 7]) + "  # seven values")
    faces = [["4"] + [str(i) for i in q] for q in QUADS]
    out.append(" ".join(faces[0][:3]))           # a face over two lines,
    out.append(" ".join(faces[0][3:]) + " 255 0 0")   # with its colour
    out.append(" ".join(faces[1] + faces[2]))    # two faces on a line
    out.append(" ".join(faces[3] + faces[4] + faces[5]))
    return "\n".join(out) + "\n"


def frame(a, b, c):
    """The axes of a Nastran system from its points A, B, C (as the reader builds them)."""
    sub = lambda p, q: [p[i] - q[i] for i in range(3)]
    cross = lambda p, q: [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2],
                          p[0] * q[1] - p[1] * q[0]]
    unit = lambda p: [x / math.sqrt(sum(y * y for y in p)) for x in p]
    e3 = unit(sub(b, a))
    e2 = unit(cross(e3, sub(c, a)))
    e1 = cross(e2, e3)
    return a, [e1, e2, e3]


def to_local(p, system):
    """Basic point `p` in `system` = (kind, origin, axes): rectangular, cylindrical (R, theta,
    z) or spherical (R, theta, phi), degrees."""
    kind, o, axes = system
    d = [p[i] - o[i] for i in range(3)]
    q = [sum(axes[k][i] * d[i] for i in range(3)) for k in range(3)]
    if kind == "R":
        return q
    if kind == "C":
        return [math.hypot(q[0], q[1]), math.degrees(math.atan2(q[1], q[0])), q[2]]
    r = math.sqrt(sum(x * x for x in q))
    return [r, math.degrees(math.acos(q[2] / r)), math.degrees(math.atan2(q[1], q[0]))]


def nastran_local_systems():
    """The box with its GRIDs in local systems: CORD2R in basic, CORD2C in it, CORD2S in the
    CORD2C (its points in cylindrical coordinates), CORD1C through three GRIDs that are
    themselves in local systems; cards in any order."""
    basic = {}
    systems = {}
    cards = ["$ the box, GRIDs in nested local coordinate systems", "BEGIN BULK"]
    def define(cid, kind, rid, a, b, c):
        o, axes = frame(a, b, c)
        systems[cid] = (kind, o, axes)
        pts = [to_local(p, systems[rid]) if rid else p for p in (a, b, c)]
        f = [repr(x) for p in pts for x in p]
        cards.append(f"CORD2{kind},{cid},{rid}," + ",".join(f[:6]))
        cards.append("+," + ",".join(f[6:]))
    define(10, "R", 0, [5.0, -3.0, 2.0], [5.6, -2.2, 2.0], [4.0, -3.0, 7.5])
    define(20, "C", 10, [1.0, 2.0, -1.0], [1.3, 2.1, 3.0], [-4.0, 0.5, 0.0])
    define(30, "S", 20, [-2.0, 1.0, 1.0], [-2.0, -3.0, 1.5], [7.0, 1.0, 2.0])
    cp = [0, 10, 20, 30, 40, 10, 20, 30]
    # CORD1C 40 through GRIDs of corners 1 (origin), 2 (z axis), 3 (xz plane).
    o, axes = frame(VERTS[1], VERTS[2], VERTS[3])
    systems[40] = ("C", o, axes)
    grids = []
    for i, v in enumerate(VERTS):
        local = to_local(v, systems[cp[i]]) if cp[i] else list(v)
        grids.append(f"GRID,{IDS[i]},{cp[i]}," + ",".join(repr(x) for x in local))
    # Elements, the CORD1C and some GRIDs before the systems they use: bulk data is unordered.
    out = cards[:2] + [f"CORD1C,40,{IDS[1]},{IDS[2]},{IDS[3]}"] + grids[:4]
    out += cards[2:] + grids[4:]
    out += ["PSHELL,1,1,1.0", "=,*1,=,*0.5", "=(2)"]  # replicating a card we ignore
    for k, q in enumerate(QUADS):
        out.append(f"CQUAD4,{k + 1},1," + ",".join(str(IDS[i]) for i in q))
    out.append("ENDDATA")
    return "\n".join(out) + "\n"


def nastran_local_point():
    """One GRID in each kind of system, where the maths of the reader's docs puts it (see
    tests/io.rs for the expected basic coordinates)."""
    return "\n".join([
        "BEGIN BULK",
        "$ x axis along basic y, origin (1, 2, 3)",
        "CORD2R         1       0      1.      2.      3.      1.      2.      4.+R1",
        "+R1           1.      3.      3.",
        "$ cylindrical, defined in system 1 by the same points",
        "CORD2C,2,1,0.,0.,0.,0.,0.,1.",
        "+,1.,0.,0.",
        "CORD2S,3,,0.,0.,0.,0.,0.,1.,",
        ",1.,0.,0.",
        "$ through GRIDs 1 (origin), 2 (z axis) and 3 (xz plane), themselves in 1, 2 and 3",
        "CORD1R,4,1,2,3",
        "GRID,1,1,1.,0.,0.",
        "GRID,2,2,2.,90.,5.",
        "GRID,3,3,2.,90.,90.",
        "GRID,4,4,0.,0.,0.",
        "GRID,5,4,0.,0.,5.4772255750516611",
        "CTRIA3,1,1,1,2,3",
        "CTRIA3,2,1,3,4,5",
        "ENDDATA",
    ]) + "\n"


def nastran_superelements():
    """The box in the main bulk data, and again shifted 10 along x in superelement 1 with the
    same GRID ids."""
    s = nastran_small()
    out = [s.split("ENDDATA")[0].rstrip("\n"), "BEGIN BULK SUPER=1"]
    for i, v in enumerate(VERTS):
        out.append(f"GRID,{IDS[i]},," + ",".join(repr(c) for c in (v[0] + 10, v[1], v[2])))
    for k, q in enumerate(QUADS):
        out.append(f"CQUAD4,{k + 1},1," + ",".join(str(IDS[i]) for i in q))
    out.append("ENDDATA")
    return "\n".join(out) + "\n"


def main():
    # -------------------------------------------------------------- valid files
    write(DATA, "box_ascii.stl", stl_ascii())
    write(DATA, "box_binary.stl", stl_binary())
    write(DATA, "box_binary_solid_header.stl", stl_binary(header=b"solid box, but binary"))
    write(DATA, "box_crlf.stl", stl_ascii().replace("\n", "\r\n"))
    write(DATA, "box_ascii.ply", ply_ascii())
    write(DATA, "box_le.ply", ply_binary("little"))
    write(DATA, "box_be.ply", ply_binary("big", coord="double", count="uchar", index="uint"))
    write(DATA, "box_le_ushort.ply",
          ply_binary("little", coord="double", count="ushort", index="short",
                     name="vertex_index", extra=False))
    # Regression: an element without properties declaring 10^18 instances reads nothing (it
    # once became a loop of 10^18 empty iterations).
    write(DATA, "box_le_empty_element_huge_count.ply",
          ply_binary("little").replace(b"element face", b"element marker 1000000000000000000\nelement face", 1))
    write(DATA, "box.obj", obj())
    write(DATA, "box.off", off("OFF"))
    write(DATA, "box_coff.off", off("COFF"))
    write(DATA, "box_noff.off", off("NOFF"))
    write(DATA, "box_small.dat", nastran_small())
    write(DATA, "box_large.nas", nastran_large())
    write(DATA, "box_free.bdf", nastran_free())
    write(DATA, "box_tabs_elements_first.dat", nastran_elements_first())
    # Lying or missing extensions: content decides.
    write(DATA, "box_obj_named.stl", obj())
    write(DATA, "box_ply_named.obj", ply_ascii())
    write(DATA, "box_stl_binary_named.dat", stl_binary())
    write(DATA, "box_off_no_extension", off("OFF"))
    write(DATA, "box_nastran.txt", nastran_small())
    # A soup written with rounding, for the tolerance weld: the box with one corner moved 1e-7.
    soup = stl_ascii().replace(" ".join(fmt(c) for c in VERTS[5]),
                               " ".join(fmt(c + 1e-7) for c in VERTS[5]), 1)
    write(DATA, "box_rounded.stl", soup)
    # Inputs other readers or the specifications accept (issue 11, item 5).
    write(DATA, "box_continued_unknown.obj", obj_continued_unknown())
    write(DATA, "box_utf16le.obj", utf16(obj(), "little"))
    write(DATA, "box_utf16be.obj", utf16(obj(), "big"))
    write(DATA, "box_created_by.ply",
          ply_ascii().replace("comment the test box", "Created by make_malformed.py"))
    write(DATA, "box_tristrips.ply", ply_tristrips())
    write(DATA, "box_tristrips_le.ply", ply_tristrips(binary=True))
    write(DATA, "box_glued.off", off("OFF").replace("OFF\n# the test box\n", "OFF", 1))
    write(DATA, "box_free_format.off", off_free_format())
    write(DATA, "box_headerless.off", off("OFF").replace("OFF\n", "", 1))
    write(DATA, "box_local_systems.bdf", nastran_local_systems())
    write(DATA, "local_systems_point.dat", nastran_local_point())
    write(DATA, "box_superelements.dat", nastran_superelements())

    # -------------------------------------------------------------- malformed files
    M = lambda name, content: write(BAD, name, content)
    M("empty.stl", b"")
    M("empty.dat", b"")
    good = stl_binary()
    M("stl_truncated.stl", good[:-20])
    M("stl_huge_count.stl", stl_binary(tris=[], count=4_000_000_000))
    M("stl_count_too_small.stl", stl_binary(count=11))
    M("stl_short_header.stl", b"\0" * 50)
    nan = bytearray(good)
    struct.pack_into("<f", nan, 84 + 3 * 50 + 12 + 12, float("nan"))  # triangle 3, corner 1, x
    M("stl_binary_nan.stl", bytes(nan))
    a = stl_ascii()
    lines = a.split("\n")
    lines[10] = "      vertex nan 0 0"  # second facet's second vertex
    M("stl_ascii_nan.stl", "\n".join(lines))
    M("stl_ascii_truncated.stl", "\n".join(a.split("\n")[:12]) + "\n")
    M("stl_ascii_misspelt.stl", a.replace("vertex", "vertx", 1))
    M("stl_ascii_two_vertices.stl",
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n"
      "endfacet\nendsolid t\n")
    M("stl_ascii_non_utf8.stl", a.encode().replace(b"vertex -1.25", b"vertex -1.2\xe9", 1))
    M("stl_ascii_no_facets.stl", "solid nothing\nendsolid nothing\n")

    ph = ply_ascii().split("\n")
    M("ply_bad_magic.ply", "\n".join(["plx"] + ph[1:]))
    M("ply_bad_format.ply", ply_ascii().replace("format ascii", "format binary_middle_endian"))
    M("ply_bad_property_type.ply", ply_ascii().replace("property float y", "property flaot y"))
    M("ply_no_end_header.ply", "\n".join(ph[:9]) + "\n")
    M("ply_negative_count.ply", ply_ascii().replace("element vertex 8", "element vertex -8"))
    M("ply_no_format.ply", ply_ascii().replace("format ascii 1.0\n", ""))
    hb = ply_binary("little", extra=False)
    M("ply_huge_vertex_count.ply", hb.replace(b"element vertex 8", b"element vertex 4000000000"))
    M("ply_huge_face_count_ascii.ply",
      ply_ascii().replace("element face 6", "element face 99999999999"))
    # A face list declaring 255 indices with only a few bytes after it.
    head = hb[: hb.index(b"end_header\n") + len(b"end_header\n")]
    body = b"".join(struct.pack("<3f", *v) for v in VERTS)
    M("ply_list_255_short.ply",
      head.replace(b"element face 6", b"element face 1").replace(
          b"element edge 1\nproperty int vertex1\nproperty int vertex2\n", b"")
      + body + b"\xff" + struct.pack("<3i", 0, 1, 2))
    M("ply_index_out_of_range.ply", ply_ascii().replace("4 0 1 2 3", "4 0 1 8 3"))
    bad_idx = bytearray(hb)
    face0 = len(head) + 8 * 12  # first face record: count byte, then four int32
    struct.pack_into("<i", bad_idx, face0 + 1 + 4 * 2, 99)
    M("ply_binary_index_out_of_range.ply", bytes(bad_idx))
    M("ply_truncated_ascii.ply", "\n".join(ph[: len(ph) - 3]) + "\n")
    M("ply_truncated_binary.ply", hb[:-30])
    M("ply_no_z.ply", ply_ascii().replace("property float z\n", ""))
    M("ply_nan_ascii.ply", ply_ascii().replace("-1.25 0.5 3.0", "-1.25 NaN 3.0", 1))
    M("ply_property_before_element.ply",
      ply_ascii().replace("comment the test box", "property float w"))
    M("ply_face_two_vertices.ply", ply_ascii().replace("4 0 1 2 3", "2 0 1"))
    M("ply_points_only.ply",
      ply_ascii().split("element face")[0] + "end_header\n"
      + "\n".join(ply_ascii().split("end_header\n")[1].split("\n")[:8]) + "\n")
    M("ply_misspelt_property.ply", ply_ascii().replace("property float z", "proprety float z"))
    M("ply_tristrips_bad_index.ply", ply_tristrips().replace(" -1 ", " -2 ", 1))
    M("ply_float_indices.ply",
      ply_ascii().replace("property list uchar int vertex_indices",
                          "property list uchar float vertex_indices"))

    o = obj()
    M("obj_index_zero.obj", o.replace("f 4 3 7 6", "f 0 3 7 6"))
    M("obj_index_out_of_range.obj", o.replace("f 4 3 7 6", "f 4 3 9 6"))
    M("obj_relative_too_far.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n")
    M("obj_nan.obj", o.replace("v 1.25 0.5 3.0", "v 1.25 nan 3.0"))
    M("obj_non_utf8.obj", o.encode().replace(b"v 1.25 0.5 3.0", b"v 1.25 0.5 3\xe90"))
    M("obj_face_two_corners.obj", o.replace("f 4 3 7 6", "f 4 3"))
    M("obj_bad_corner.obj", o.replace("f 4 3 7 6", "f 4 x/2 7 6"))
    M("obj_missing_coordinate.obj", o.replace("v 1.25 0.5 3.0", "v 1.25 0.5"))
    M("obj_continued_bad_corner.obj", o.replace("f 4 3 7 6", "f 4 3 \\\n  7 x/2 6"))
    M("obj_vertex_without_keyword.obj", o.replace("v 1.25 0.5 3.0", "1.25 0.5 3.0"))
    M("obj_utf16_unpaired_surrogate.obj",
      utf16(o, "little").replace("usemtl".encode("utf-16-le"),
                                 b"\x00\xd8" + "semtl".encode("utf-16-le")))
    M("obj_points_only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1 2 3\n")

    f = off()
    M("off_huge_counts.off", "OFF\n4000000000 4000000000 0\n0 0 0\n")
    M("off_negative_count.off", f.replace("8 6 12", "-8 6 12"))
    M("off_truncated.off", "\n".join(f.split("\n")[:14]) + "\n")
    M("off_index_out_of_range.off", f.replace("4 0 1 2 3", "4 0 1 2 8"))
    M("off_4d.off", f.replace("OFF", "4OFF", 1))
    M("off_binary.off", "OFF BINARY\n" + "\0\0\0\x08")
    # OFF is free-format: a short face reads on into the next line, so only the last one
    # can be short.
    M("off_face_too_few.off", f.rsplit("\n4 ", 1)[0] + "\n4 0 1\n")
    M("off_glued_bad_count.off", f.replace("OFF\n# the test box\n8", "OFF8x", 1))
    M("off_headerless_truncated.off", "\n".join(f.split("\n")[2:14]) + "\n")
    M("off_nan.off", f.replace("1.25 0.5 3.0", "1.25 inf 3.0", 1))

    s = nastran_small()
    M("nastran_unknown_grid.dat", s.replace(f8(2) + f8(99999), f8(2) + f8(4242), 1))
    M("nastran_ctria3_missing_field.dat",
      s.split("CTRIA3")[0] + "CTRIA3       101       1     640      33\nENDDATA\n")
    M("nastran_bad_exponent.dat", s.replace(f8("1.25+0"), f8("1.25+"), 1))
    M("nastran_duplicate_grid.dat", s.replace("GRID    " + f8(17), "GRID    " + f8(1001), 1))
    M("nastran_nonzero_cp.dat",
      s.replace("GRID    " + f8(2) + f8(""), "GRID    " + f8(2) + f8(5), 1))
    M("nastran_non_utf8.dat", s.encode().replace(b"GRID    " + f8(5).encode(),
                                                 b"GRID    " + b"      \xb05", 1))
    M("nastran_orphan_continuation.dat", "BEGIN BULK\n+C1          1.0     2.0\nENDDATA\n")
    M("nastran_include.bdf", "BEGIN BULK\nINCLUDE 'mesh.bdf'\nENDDATA\n")
    M("nastran_grid_id_not_integer.dat", s.replace("GRID    " + f8(33), "GRID    " + f8("33.5"), 1))
    M("nastran_no_elements.dat", s.split("PSHELL")[0] + "ENDDATA\n")
    M("nastran_free_bad_real.bdf", "GRID,1,,0.,0.,0.\nGRID,2,,1.0E,0.,0.\n")
    M("nastran_cord_cycle.dat", "BEGIN BULK\nGRID,1,1,0.,0.,0.\nCORD2R,1,2,0.,0.,0.,0.,0.,1.\n"
      "+,1.,0.,0.\nCORD2C,2,1,0.,0.,0.,0.,0.,1.\n+,1.,0.,0.\nENDDATA\n")
    M("nastran_cord_collinear.dat", "BEGIN BULK\nGRID,1,7,1.,2.,3.\n$ C on the z axis\n"
      "CORD2S,7,0,0.,0.,0.,0.,0.,1.\n+,0.,0.,2.\nENDDATA\n")
    M("nastran_replication.bdf",
      nastran_free().replace("GRID,2,,", "=,*1,=,*0.5,==\nGRID,2,,", 1))
    M("nastran_super_unknown_grid.dat",
      nastran_superelements().replace("BEGIN BULK SUPER=1\nGRID,1001,,", "BEGIN BULK SUPER=1\nGRID,1000,,"))
    M("nastran_auxmodel.dat", nastran_small().replace("BEGIN BULK", "BEGIN BULK AUXMODEL=1"))
    M("unknown_format.bin", "hello, world\nthis is no mesh\n")


if __name__ == "__main__":
    main()
