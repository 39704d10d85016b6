"""Shared helpers of the headless tests: fixture paths, the fixture parts as FreeCAD solids."""

import json
import os
import sys

import FreeCAD as App


def repo_root():
    """The shape-terra checkout: SHAPE_TERRA_REPO, else found through this file's real path
    (the add-on is usually linked into FreeCAD's Mod folder)."""
    env = os.environ.get("SHAPE_TERRA_REPO")
    if env:
        return env
    here = os.path.realpath(__file__)
    # <repo>/freecad_addon/freecad/shape_terra/tests/util.py
    return os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(here)))))


def fixtures_dir():
    """Where the fixture meshes and truth files are."""
    return os.environ.get("SHAPE_TERRA_FIXTURES") or os.path.join(repo_root(), "fixtures")


def fixture(rel):
    """Absolute path of a fixture file; raises with a hint when fixtures are missing."""
    p = os.path.join(fixtures_dir(), rel)
    if not os.path.isfile(p):
        raise FileNotFoundError("fixture %s not found (set SHAPE_TERRA_FIXTURES or SHAPE_TERRA_REPO)" % p)
    return p


def truth_io():
    """The plain-python fixture readers of scripts/fixtures/truth.py."""
    d = os.path.join(repo_root(), "scripts", "fixtures")
    if d not in sys.path:
        sys.path.insert(0, d)
    import truth

    return truth


def load_truth(rel):
    """The truth document of a fixture (path relative to fixtures/)."""
    with open(fixture(rel)) as fh:
        return json.load(fh)


def boss_circle_solid():
    """The solid of fixture block_top/boss_circle: a 60 x 40 x 20 block with a radius-8 boss of
    height 10 centred on its top face (fixtures/README.md, scripts/fixtures/generate.py)."""
    import Part

    block = Part.makeBox(60.0, 40.0, 20.0)
    boss = Part.makeCylinder(8.0, 11.0, App.Vector(30.0, 20.0, 19.0))
    return block.fuse(boss).removeSplitter()


def pocket_rect_solid():
    """The solid of fixture block_top/pocket_rect: the block with a 24 x 14 pocket of depth 8
    centred on its top face."""
    import Part

    block = Part.makeBox(60.0, 40.0, 20.0)
    tool = Part.makeBox(24.0, 14.0, 9.0, App.Vector(30.0 - 12.0, 20.0 - 7.0, 12.0))
    return block.cut(tool).removeSplitter()


#: The round holes of holes_boss_solid: (x, y, radius, depth or None for through), on the
#: block's top face at z 20.
HOLES = ((12.0, 20.0, 4.0, 8.0), (48.0, 20.0, 3.0, None))


def holes_boss_solid():
    """A 60 x 40 x 20 block with, on its top face, a blind hole (radius 4, depth 8), a through
    hole (radius 3) and a radius-6 boss of height 8 between them (HOLES gives the holes)."""
    import Part

    s = Part.makeBox(60.0, 40.0, 20.0)
    s = s.fuse(Part.makeCylinder(6.0, 9.0, App.Vector(30.0, 20.0, 19.0)))
    for x, y, r, depth in HOLES:
        if depth is None:
            s = s.cut(Part.makeCylinder(r, 22.0, App.Vector(x, y, -1.0)))
        else:
            s = s.cut(Part.makeCylinder(r, depth + 1.0, App.Vector(x, y, 20.0 - depth)))
    return s.removeSplitter()


def add_part(doc, shape, name="Part"):
    """A Part::Feature holding ``shape``."""
    o = doc.addObject("Part::Feature", name)
    o.Shape = shape
    doc.recompute()
    return o


def add_mesh(doc, path, name="Mesh"):
    """A Mesh::Feature read from ``path``."""
    import Mesh

    o = doc.addObject("Mesh::Feature", name)
    o.Mesh = Mesh.Mesh(path)
    doc.recompute()
    return o


def key(p, nd=4):
    """A coordinate key for matching vertices across meshes (PLY stores float32)."""
    return (round(p[0], nd) + 0.0, round(p[1], nd) + 0.0, round(p[2], nd) + 0.0)
