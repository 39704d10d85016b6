"""Truth comparison: the command's core on fixture parts, the feature objects checked against
the fixture truth (fixtures/README.md). These pass once the recognizer finds features; until
then they fail, visibly, with one TRUTH line per fixture on the console.

Tolerances (the same for every fixture): same number of features; each truth feature matched
by a distinct result object of the same kind whose direction is within 10 degrees (up to sign
for through features), height within 10 % (or 0.5 mm), profile shape equal, area within 15 %,
and, for mesh fixtures, vertex IoU at least 0.5 (Jaccard index of the vertex sets).
"""

import math
import unittest

import FreeCAD as App

from freecad.shape_terra import core
from freecad.shape_terra.tests import util

ANGLE_DEG = 10.0
HEIGHT_REL, HEIGHT_ABS = 0.10, 0.5
AREA_REL = 0.15
MIN_IOU = 0.5

MESH_FIXTURES = (
    "block_top/boss_circle.uniform2",
    "block_top/pocket_rect.uniform2",
    "block_top/boss_hex.uniform2",
    "multi_face/three_faces.uniform2",
)


def iou(a, b):
    a, b = set(a), set(b)
    return len(a & b) / len(a | b) if a | b else 0.0


def mismatch(t, o, check_vertices):
    """Why result object ``o`` does not match truth feature ``t`` ('' when it does)."""
    if o.Kind != t["kind"]:
        return "kind %s, want %s" % (o.Kind, t["kind"])
    d = App.Vector(*t["direction"])
    cos = o.Direction.dot(d) / max(o.Direction.Length * d.Length, 1e-12)
    if t.get("through"):
        cos = abs(cos)
    ang = math.degrees(math.acos(max(-1.0, min(1.0, cos))))
    if ang > ANGLE_DEG:
        return "direction %.1f deg off" % ang
    h = o.Height.Value
    if abs(h - t["height"]) > max(HEIGHT_REL * t["height"], HEIGHT_ABS):
        return "height %.3f, want %.3f" % (h, t["height"])
    if o.Profile != t["profile"]["shape"]:
        return "profile %s, want %s" % (o.Profile, t["profile"]["shape"])
    a = o.Area.Value
    if abs(a - t["profile"]["area"]) > AREA_REL * t["profile"]["area"]:
        return "area %.2f, want %.2f" % (a, t["profile"]["area"])
    if check_vertices:
        j = iou(o.Vertices, t["vertices"])
        if j < MIN_IOU:
            return "vertex IoU %.2f" % j
    return ""


class TruthTest(unittest.TestCase):
    def setUp(self):
        self.doc = App.newDocument("ShapeTerraTruth")

    def tearDown(self):
        App.closeDocument(self.doc.Name)

    def compare(self, name, group, truth, check_vertices):
        objs = [o for o in group.Group if hasattr(o, "Kind")]
        free = list(objs)
        problems = []
        for t in truth["features"]:
            why = []
            for o in free:
                w = mismatch(t, o, check_vertices)
                if not w:
                    free.remove(o)
                    break
                why.append("%s: %s" % (o.Label, w))
            else:
                problems.append("truth feature %d (%s %s): no match [%s]"
                                % (t["id"], t["kind"], t["profile"]["shape"], "; ".join(why) or "no features"))
        if free:
            problems.append("extra features: %s" % ", ".join(o.Label for o in free))
        matched = len(truth["features"]) - sum(1 for p in problems if p.startswith("truth"))
        App.Console.PrintMessage("TRUTH %-34s %d/%d features matched, %d found\n" % (name, matched, len(truth["features"]), len(objs)))
        self.assertFalse(problems, "%s: %s" % (name, " | ".join(problems)))

    def run_mesh_fixture(self, rel):
        truth = util.load_truth(rel + ".truth.json")
        mesh = util.add_mesh(self.doc, util.fixture("%s/%s" % (rel.split("/")[0], truth["mesh"])))
        self.assertEqual(mesh.Mesh.CountPoints, truth["mesh_info"]["vertices"])
        group = core.recognize(mesh)
        self.compare(rel, group, truth, check_vertices=True)

    def test_the_matcher_rejects_wrong_features(self):
        """The comparison can fail: a real result object against altered truth."""
        import copy

        truth = util.load_truth("block_top/boss_circle.uniform2.truth.json")
        mesh = util.add_mesh(self.doc, util.fixture("block_top/boss_circle.uniform2.ply"))
        objs = [o for o in core.recognize(mesh).Group if hasattr(o, "Kind")]
        self.assertEqual(len(objs), 1)
        t = truth["features"][0]
        self.assertEqual(mismatch(t, objs[0], True), "")
        for field, value, word in (
            ("kind", "pocket", "kind"),
            ("direction", [1.0, 0.0, 0.0], "direction"),
            ("height", 2 * t["height"], "height"),
            ("vertices", t["vertices"][: len(t["vertices"]) // 3], "IoU"),
        ):
            bad = copy.deepcopy(t)
            bad[field] = value
            self.assertIn(word, mismatch(bad, objs[0], True))
        bad = copy.deepcopy(t)
        bad["profile"]["shape"] = "hexagon"
        self.assertIn("profile", mismatch(bad, objs[0], True))

    def test_truth_boss_circle_mesh(self):
        self.run_mesh_fixture(MESH_FIXTURES[0])

    def test_truth_pocket_rect_mesh(self):
        self.run_mesh_fixture(MESH_FIXTURES[1])

    def test_truth_boss_hex_mesh(self):
        self.run_mesh_fixture(MESH_FIXTURES[2])

    def test_truth_three_faces_mesh(self):
        self.run_mesh_fixture(MESH_FIXTURES[3])

    def test_truth_every_uniform2_mesh(self):
        """Every fixture of the uniform2 variant (the add-on's own 2 mm tessellation), through
        the document layer: read as a Mesh feature, recognized, objects compared (curved hosts
        and the realistic parts included). The families of truth.BASELINE_FAMILIES (none now)
        would be left out: the place to name a family the recognizer is not yet held to."""
        tio = util.truth_io()
        truths = [t for t in tio.iter_truths(util.fixtures_dir(), variant="uniform2")
                  if t["family"] not in tio.BASELINE_FAMILIES]
        self.assertGreater(len(truths), 10)
        for truth in truths:
            name = "%s/%s" % (truth["family"], truth["part"])
            with self.subTest(fixture=name):
                doc = App.newDocument("ShapeTerraTruthAll")
                try:
                    mesh = util.add_mesh(doc, truth["mesh_path"])
                    self.compare(name, core.recognize(mesh), truth, check_vertices=True)
                finally:
                    App.closeDocument(doc.Name)

    def test_truth_boss_circle_solid(self):
        """The part built as a FreeCAD solid and tessellated by the add-on (2 mm)."""
        truth = util.load_truth("block_top/boss_circle.uniform2.truth.json")
        part = util.add_part(self.doc, util.boss_circle_solid())
        self.compare("boss_circle (solid)", core.recognize(part), truth, check_vertices=False)

    def test_truth_pocket_rect_solid(self):
        truth = util.load_truth("block_top/pocket_rect.uniform2.truth.json")
        part = util.add_part(self.doc, util.pocket_rect_solid())
        self.compare("pocket_rect (solid)", core.recognize(part), truth, check_vertices=False)


if __name__ == "__main__":
    unittest.main()
