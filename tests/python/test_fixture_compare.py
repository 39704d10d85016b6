"""The fixture check (scripts/fixtures/compare.py) accepts a retriangulated surface and
refuses a changed one.

OpenSCAD cuts a planar face with holes into triangles differently from run to run, so the
regeneration check compares oriented surfaces, not triangle lists. These tests build a unit
cube whose faces are split along either diagonal and check what the comparison says.

    python3 -m pytest tests/python/test_fixture_compare.py
"""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "scripts" / "fixtures"))
import compare  # noqa: E402

PTS = [(x, y, z) for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)]
# Each face as an outward-facing quad of corner indices (index = 4x + 2y + z).
QUADS = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def cube(diagonals):
    """The cube's triangles, face f split along its first (0) or second (1) diagonal."""
    tris = []
    for (a, b, c, d), k in zip(QUADS, diagonals):
        tris += [(a, b, c), (a, c, d)] if k == 0 else [(a, b, d), (b, c, d)]
    return tris


def test_the_quads_face_outward():
    area, volume = compare.area_and_volume(PTS, cube([0] * 6))
    assert abs(area - 6.0) < 1e-12 and abs(volume - 1.0) < 1e-12


def test_another_split_of_the_faces_is_the_same_surface():
    assert compare.same_surface(PTS, cube([0] * 6), PTS, cube([1, 0, 1, 0, 1, 1]))


def test_a_reversed_face_is_not():
    tris = cube([0] * 6)
    tris[0] = tris[0][::-1]
    tris[1] = tris[1][::-1]
    assert not compare.same_surface(PTS, cube([0] * 6), PTS, tris)


def test_a_moved_vertex_with_another_split_is_not():
    # (With the same triangles, moved vertices are caught by compare()'s position check.)
    moved = list(PTS)
    moved[7] = (1.0, 1.0, 1.2)
    assert not compare.same_surface(PTS, cube([0] * 6), moved, cube([1] * 6))


def test_a_triangle_across_an_edge_is_not():
    # Same vertices, same triangle count, but one face pair cut across the cube's edge
    # (a tetrahedron-like dent): area and coverage both change.
    tris = cube([0] * 6)
    tris[0] = (0, 1, 7)
    assert not compare.same_surface(PTS, cube([0] * 6), PTS, tris)


def test_renumbered_vertices_are_carried_back():
    perm = [3, 7, 0, 5, 1, 6, 2, 4]  # new index of old vertex i is perm[i]
    new_pts = [None] * 8
    for i, j in enumerate(perm):
        new_pts[j] = PTS[i]
    new_tris = [tuple(perm[i] for i in t) for t in cube([1] * 6)]
    back = compare.renumbering(PTS, new_pts)
    assert compare.reorder(new_pts, back) == PTS
    assert compare.same_surface(PTS, cube([0] * 6), PTS, [tuple(back[i] for i in t) for t in new_tris])
    assert compare.renumbering(PTS, new_pts[:7] + [(2.0, 0.0, 0.0)]) is None


def _radial_feature(shape):
    """A truth feature on a curved host of radius 10 whose axis is radial (direction +Z)."""
    host = {"shape": shape, "radius": 10.0, "point": [1.0, 2.0, 13.0], "normal": [0.0, 0.0, 1.0]}
    if shape == "cylinder":
        host.update(axis=[1.0, 0.0, 0.0], axis_point=[1.0, 2.0, 3.0])
    else:
        host.update(center=[1.0, 2.0, 3.0])
    return {"id": 0, "kind": "pocket", "direction": [0.0, 0.0, 1.0], "host": host}


def test_curved_hosts_are_validated_by_their_shape():
    for shape in ("cylinder", "sphere"):
        f = _radial_feature(shape)
        assert compare.soft_field_problems(f) == []
        bad = _radial_feature(shape)
        bad["host"]["radius"] = 0.0
        assert compare.soft_field_problems(bad)
        bad = _radial_feature(shape)
        bad["host"]["point"] = [1.0, 2.0, 14.0]  # not at the radius along the direction
        assert compare.soft_field_problems(bad)
    bad = _radial_feature("cylinder")
    bad["host"]["axis"] = [0.0, 0.6, 0.8]  # the direction is not normal to it
    assert compare.soft_field_problems(bad)
    bad = _radial_feature("cylinder")
    del bad["host"]["axis_point"]
    assert compare.soft_field_problems(bad)


def _cone_feature():
    """A truth feature on a 45-degree cone (apex at the origin, axis +Z): at the host point
    (10, 0, 10) the radius is 10 and the outward normal (1, 0, -1) / sqrt 2."""
    s = 0.5 ** 0.5
    host = {"shape": "cone", "axis": [0.0, 0.0, 1.0], "apex": [0.0, 0.0, 0.0],
            "half_angle_deg": 45.0, "radius": 10.0, "point": [10.0, 0.0, 10.0],
            "normal": [s, 0.0, -s]}
    return {"id": 0, "kind": "pocket", "direction": [s, 0.0, -s], "host": host}


def test_cone_hosts_are_validated_by_their_shape():
    assert compare.soft_field_problems(_cone_feature()) == []
    for key, value in (("half_angle_deg", 90.0), ("half_angle_deg", 40.0), ("radius", 9.0),
                       ("point", [10.0, 0.0, 11.0]), ("axis", [0.0, 0.6, 0.6]), ("apex", None)):
        bad = _cone_feature()
        bad["host"][key] = value
        assert compare.soft_field_problems(bad), (key, value)
    bad = _cone_feature()
    bad["direction"] = bad["host"]["normal"] = [1.0, 0.0, 0.0]  # radial, not the cone's normal
    assert compare.soft_field_problems(bad)
