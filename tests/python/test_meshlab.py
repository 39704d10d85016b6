"""MeshLab (through pymeshlab, its Python interface) opens what `shape-terra` writes.

`shape-terra heat --out OUT.ply` writes the retention level and value of every vertex as
per-vertex PLY properties and one of them again as `quality` (`--quality level|value`), which
MeshLab shows with Colorize by quality; `recognize --colored` writes vertex colours. Each test
reads the same PLY with plain numpy and checks that MeshLab sees exactly those numbers.
PyMeshLab 2025.07 does not load other (custom) PLY properties (PyMeshLab issues 368, 385):
that check is an expected failure that turns into a pass when it does.

Run from the repository root after `cargo build --bin shape-terra`:

    python3 -m pytest tests/python/test_meshlab.py

The binary is `$SHAPE_TERRA_BIN` if set, else target/debug/shape-terra (then target/release).
"""

import json
import os
import pathlib
import subprocess

import numpy as np
import pymeshlab
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def binary():
    env = os.environ.get("SHAPE_TERRA_BIN")
    if env:
        return env
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "shape-terra"
        if p.exists():
            return str(p)
    pytest.fail("shape-terra is not built: run `cargo build --bin shape-terra` first")


def torus(path, big_r=30.0, small_r=10.0, nu=48, nv=16):
    """A torus as OBJ: its retention varies around the tube (the inner ring keeps heat
    differently from the outer one), so the values are not all alike."""
    u = np.arange(nu) * 2 * np.pi / nu
    v = np.arange(nv) * 2 * np.pi / nv
    uu, vv = np.meshgrid(u, v, indexing="ij")
    x = (big_r + small_r * np.cos(vv)) * np.cos(uu)
    y = (big_r + small_r * np.cos(vv)) * np.sin(uu)
    z = small_r * np.sin(vv)
    pts = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    idx = lambda i, j: (i % nu) * nv + (j % nv)
    tris = []
    for i in range(nu):
        for j in range(nv):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            tris += [(a, b, c), (a, c, d)]
    with open(path, "w") as f:
        for p in pts:
            f.write("v %.17g %.17g %.17g\n" % tuple(p))
        for t in tris:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))
    return pts, np.array(tris)


PLY_TYPES = {"float": "<f4", "double": "<f8", "uchar": "u1", "int": "<i4", "uint": "<u4"}


def read_ply(path):
    """A binary little-endian PLY with vertices then `list uchar int` triangles, read with
    numpy alone: (vertex record array, faces as an (F, 3) array)."""
    data = pathlib.Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert header[0] == "ply"
    assert header[1] == "format binary_little_endian 1.0"
    elements, current = [], None
    for line in header[2:]:
        w = line.split()
        if w[0] == "element":
            current = (w[1], int(w[2]), [])
            elements.append(current)
        elif w[0] == "property" and w[1] != "list":
            current[2].append((w[2], PLY_TYPES[w[1]]))
        elif w[0] == "property":
            assert w[1:] == ["list", "uchar", "int", "vertex_indices"]
    (vname, nv, vprops), (fname, nf, _) = elements
    assert (vname, fname) == ("vertex", "face")
    vertices = np.frombuffer(data, dtype=np.dtype(vprops), count=nv, offset=end)
    fdt = np.dtype([("n", "u1"), ("i", "<i4", (3,))])
    faces = np.frombuffer(data, dtype=fdt, count=nf, offset=end + vertices.nbytes)
    assert (faces["n"] == 3).all()
    assert end + vertices.nbytes + faces.nbytes == len(data)
    return vertices, faces["i"]


def run(*args):
    r = subprocess.run([binary(), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


def load(path):
    """The MeshSet holding `path` (the mesh lives only as long as its MeshSet: keep it)."""
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    return ms


def heat(tmp_path, quality):
    """Runs `heat` on a torus; returns (points, triangles, the PLY path)."""
    pts, tris = torus(tmp_path / "torus.obj")
    out = tmp_path / f"heat-{quality}.ply"
    run("heat", tmp_path / "torus.obj", "--out", out, "--k", "100", "--t-min", "0.01",
        "--quality", quality)
    return pts, tris, out


def test_meshlab_sees_the_retention_of_every_vertex(tmp_path):
    pts, tris, out_level = heat(tmp_path, "level")
    _, _, out_value = heat(tmp_path, "value")
    vertices, faces = read_ply(out_level)
    assert vertices.dtype.names == (
        "x", "y", "z", "retention_level", "retention_value", "quality")
    assert len(vertices) == len(pts)
    np.testing.assert_array_equal(faces, tris)
    level = vertices["retention_level"].astype(np.float64)
    value = vertices["retention_value"].astype(np.float64)
    assert np.isfinite(level).all() and np.isfinite(value).all()
    # The torus is not a sphere: the retention differs between vertices.
    assert value.max() > value.min() * 1.01
    assert level.max() > level.min()
    # The second run wrote the same retention, with the value as quality.
    other, _ = read_ply(out_value)
    np.testing.assert_array_equal(other["retention_level"], vertices["retention_level"])
    np.testing.assert_array_equal(other["retention_value"], vertices["retention_value"])

    for out, quality in ((out_level, level), (out_value, value)):
        ms = load(out)
        m = ms.current_mesh()
        assert m.vertex_number() == len(pts)
        assert m.face_number() == len(tris)
        np.testing.assert_allclose(m.vertex_matrix(), pts, rtol=0, atol=1e-5 * 40)
        np.testing.assert_array_equal(m.face_matrix(), tris)
        # MeshLab's vertex quality: exactly the numbers the tool wrote.
        assert m.has_vertex_scalar()
        np.testing.assert_array_equal(m.vertex_scalar_array(), quality)


@pytest.mark.xfail(
    raises=pymeshlab.PyMeshLabException, strict=False,
    reason="PyMeshLab (2025.07) does not load custom PLY vertex properties: "
           "cnr-isti-vclab/PyMeshLab issues 368 and 385")
def test_meshlab_custom_attributes_hold_the_retention(tmp_path):
    _, _, out = heat(tmp_path, "level")
    vertices, _ = read_ply(out)
    ms = load(out)
    m = ms.current_mesh()
    for name in ("retention_level", "retention_value"):
        np.testing.assert_array_equal(
            m.vertex_custom_scalar_attribute_array(name), vertices[name].astype(np.float64))


def test_meshlab_sees_the_feature_colours(tmp_path):
    torus(tmp_path / "torus.obj", nu=24, nv=8)
    out = tmp_path / "colored.ply"
    r = run("recognize", tmp_path / "torus.obj", "--json", "-", "--colored", out,
            "--eigenpairs", "50", "--refine", "never")
    report = json.loads(r.stdout)
    vertices, _ = read_ply(out)
    rgb = np.stack([vertices["red"], vertices["green"], vertices["blue"]], axis=1)
    grey = np.array([170, 170, 170])
    assert (rgb[report["leftover"]] == grey).all()
    ms = load(out)
    m = ms.current_mesh()
    assert m.has_vertex_color()
    colours = m.vertex_color_matrix()
    np.testing.assert_allclose(colours[:, :3] * 255.0, rgb, atol=0.5)
    # Feature vertices are coloured, and `feature` holds their id.
    for f in report["features"]:
        assert (rgb[f["vertices"]] != grey).any(axis=1).all()
        assert (vertices["feature"][f["vertices"]] == f["id"]).all()
    assert (vertices["feature"][report["leftover"]] == -1).all()
