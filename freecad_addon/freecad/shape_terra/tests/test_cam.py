"""The CAM hand-off, headless: Path drilling operations from the recognized round holes of a
FreeCAD-built solid (util.holes_boss_solid: a blind hole, a through hole and a boss)."""

import unittest

import FreeCAD as App

from freecad.shape_terra import cam, core
from freecad.shape_terra.tests import util


def hole_at(x, y):
    for h in util.HOLES:
        if abs(h[0] - x) < 1e-6 and abs(h[1] - y) < 1e-6:
            return h
    return None


class CamTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.doc = App.newDocument("ShapeTerraCam")
        cls.doc.UndoMode = 1
        App.setActiveDocument(cls.doc.Name)
        cls.part = util.add_part(cls.doc, util.holes_boss_solid(), "Holes")
        cls.group = core.recognize(cls.part, max_length=2.0, skip_heat=True)

    @classmethod
    def tearDownClass(cls):
        App.closeDocument(cls.doc.Name)

    def names(self):
        return sorted(o.Name for o in self.doc.Objects)

    def test_round_holes_are_the_circle_pockets_with_their_walls(self):
        holes, skipped = cam.round_holes(self.group)
        self.assertEqual(skipped, [])
        self.assertEqual(len(holes), len(util.HOLES))
        for h in holes:
            face = self.part.Shape.getElement(h.face)
            c = face.Surface.Center
            x, y, r, depth = hole_at(c.x, c.y)
            self.assertEqual(face.Surface.__class__.__name__, "Cylinder")
            self.assertAlmostEqual(face.Surface.Radius, r, places=6)
            self.assertIn(h.face, core.source_face_names(h.feature))
            self.assertAlmostEqual(h.diameter, 2 * r, delta=1e-4)
            self.assertAlmostEqual(h.start, 20.0, places=4)
            self.assertAlmostEqual(h.final, 20.0 - depth if depth else 0.0, places=4)

    def test_drilling_in_a_new_job_matches_the_holes(self):
        before, undo = self.names(), self.doc.UndoCount
        job, ops, skipped = cam.make_drilling(self.group)
        try:
            self.assertEqual(self.doc.UndoCount, undo + 1, "one undo step")
            self.assertIn(job, cam.jobs_of(self.doc))
            self.assertEqual(len(ops), 2)  # two diameters and depths: one operation each
            drilled = set()
            for op in ops:
                self.assertIn(op, job.Operations.Group)
                self.assertEqual(len(op.Base), 1)
                model, subs = op.Base[0]
                # base geometry on the job's clone of the solid, the hole's cylindrical wall
                self.assertIn(model, job.Model.Group)
                self.assertIs(job.Proxy.baseObject(job, model), self.part)
                self.assertEqual(len(subs), 1)
                face = model.Shape.getElement(subs[0])
                c = face.Surface.Center
                x, y, r, depth = hole_at(c.x, c.y)
                self.assertEqual(face.Surface.__class__.__name__, "Cylinder")
                self.assertAlmostEqual(face.Surface.Radius, r, places=6)
                # depths and diameter from the report
                self.assertAlmostEqual(op.StartDepth.Value, 20.0, places=4)
                self.assertAlmostEqual(op.FinalDepth.Value, 20.0 - depth if depth else 0.0, places=4)
                self.assertAlmostEqual(op.ToolController.Tool.Diameter.Value, 2 * r, delta=1e-4)
                self.assertAlmostEqual(op.ShapeTerraDiameter.Value, 2 * r, delta=1e-4)
                fid, = op.ShapeTerraFeatures
                self.assertEqual(core.feature_objects(self.group)[fid].Kind, "pocket")
                # Path runs headless: one canned drilling cycle at the hole, down to the floor
                cycles = [c for c in op.Path.Commands if c.Name in ("G81", "G82", "G83")]
                self.assertEqual(len(cycles), 1, [c.Name for c in op.Path.Commands])
                p = cycles[0].Parameters
                self.assertAlmostEqual(p["X"], x, places=4)
                self.assertAlmostEqual(p["Y"], y, places=4)
                self.assertAlmostEqual(p["Z"], 20.0 - depth if depth else 0.0, places=4)
                drilled.add((x, y))
            self.assertEqual(drilled, {(h[0], h[1]) for h in util.HOLES})

            # into the existing job: two more operations, the drills reused
            tcs = len(job.Tools.Group)
            job2, ops2, _ = cam.make_drilling(self.group, job)
            self.assertIs(job2, job)
            self.assertEqual(len(job.Tools.Group), tcs)
            self.assertEqual(len(job.Operations.Group), 4)
            self.assertEqual({o.ToolController.Name for o in ops2}, {o.ToolController.Name for o in ops})
        finally:
            while self.doc.UndoCount > undo:
                self.doc.undo()
        self.assertEqual(self.names(), before)

    def test_nothing_to_drill_is_an_error_and_changes_nothing(self):
        boss = util.add_part(self.doc, util.boss_circle_solid(), "Boss")
        g = core.recognize(boss, max_length=4.0, skip_heat=True)
        before, undo = self.names(), self.doc.UndoCount
        with self.assertRaisesRegex(cam.CamError, "no round hole"):
            cam.make_drilling(g)
        mesh = util.add_mesh(self.doc, util.fixture("through/through_circle.raw.ply"))
        gm = core.recognize(mesh, skip_heat=True)
        with self.assertRaisesRegex(cam.CamError, "not a solid"):
            cam.make_drilling(gm)
        other = util.add_part(self.doc, util.holes_boss_solid(), "Other")
        import PathScripts.PathJob as PathJob

        job = PathJob.Create("Job", [other])
        with self.assertRaisesRegex(cam.CamError, "does not machine"):
            cam.make_drilling(self.group, job)
        self.assertEqual(len(job.Operations.Group), 0)


if __name__ == "__main__":
    unittest.main()
