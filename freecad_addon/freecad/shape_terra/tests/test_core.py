"""Plumbing tests of the document logic against the real library (must pass whatever the
recognizer finds): tessellation, regions, the result group, undo, errors."""

import json
import math
import threading
import unittest

import FreeCAD as App

from freecad.shape_terra import core
from shape_terra import binding
from freecad.shape_terra.tests import util


def object_names(doc):
    return sorted(o.Name for o in doc.Objects)


class CoreTest(unittest.TestCase):
    def setUp(self):
        self.doc = App.newDocument("ShapeTerraTest")
        self.doc.UndoMode = 1

    def tearDown(self):
        App.closeDocument(self.doc.Name)

    # -- tessellation ------------------------------------------------------------

    def test_face_by_face_tessellation_reproduces_the_whole_shape_mesher(self):
        """core.tessellate (one face at a time, welded) gives exactly the vertices and triangles
        of MeshPart.meshFromShape(Shape=solid, MaxLength=2), the fixture generator's mesher."""
        import MeshPart

        solid = util.boss_circle_solid()
        data = core.tessellate(solid, 2.0)
        whole = MeshPart.meshFromShape(Shape=solid, MaxLength=2.0)
        pts, tris = whole.Topology
        self.assertEqual(len(data.points), len(pts))
        self.assertEqual(len(data.triangles), len(tris))
        self.assertEqual({util.key(p, 6) for p in data.points}, {util.key(p, 6) for p in pts})
        m = data.to_mesh()
        self.assertTrue(m.isSolid(), "the welded face meshes must form a closed surface")
        self.assertFalse(m.hasNonManifolds())
        # the same size of mesh as the fixture made from this part
        truth = util.load_truth("block_top/boss_circle.uniform2.truth.json")
        self.assertAlmostEqual(len(data.points), truth["mesh_info"]["vertices"], delta=0.05 * len(data.points))
        # every triangle is tagged with the CAD face it came from
        self.assertEqual(len(data.facet_faces), len(data.triangles))
        self.assertEqual(set(data.facet_faces), set(range(len(solid.Faces))))

    def test_max_length_controls_the_tessellation(self):
        coarse = core.tessellate(util.boss_circle_solid(), 4.0)
        fine = core.tessellate(util.boss_circle_solid(), 2.0)
        self.assertLess(len(coarse.points), len(fine.points) / 2)
        for a, b, c in coarse.triangles[:500]:
            for i, j in ((a, b), (b, c), (c, a)):
                p, q = coarse.points[i], coarse.points[j]
                self.assertLess(math.dist(p, q), 4.0 * 1.5)

    def test_tessellation_respects_placement(self):
        part = util.add_part(self.doc, util.boss_circle_solid())
        part.Placement = App.Placement(App.Vector(100, 0, 0), App.Rotation())
        self.doc.recompute()
        data = core.mesh_data_of(part, 2.0)
        self.assertAlmostEqual(min(p[0] for p in data.points), 100.0, places=6)
        self.assertAlmostEqual(max(p[0] for p in data.points), 160.0, places=6)

    def test_a_partdesign_body_is_a_solid_target(self):
        base = util.add_part(self.doc, util.boss_circle_solid(), "Base")
        body = self.doc.addObject("PartDesign::Body", "Body")
        body.BaseFeature = base
        self.doc.recompute()
        self.assertTrue(core.is_supported(body))
        self.assertEqual(len(core.mesh_data_of(body, 4.0).points), len(core.tessellate(base.Shape, 4.0).points))
        import Part

        sketchless = util.add_part(self.doc, Part.makeCircle(5.0), "Circle")
        self.assertFalse(core.is_supported(sketchless))

    def test_cancel_stops_the_tessellation(self):
        ev = threading.Event()
        seen = []

        def progress(stage, f):
            seen.append(f)
            ev.set()

        with self.assertRaises(binding.CancelledError):
            core.tessellate(util.boss_circle_solid(), 2.0, progress, ev)
        self.assertEqual(len(seen), 1, "stops after the first face")

    # -- regions -----------------------------------------------------------------

    def test_face_selection_gives_the_vertices_of_that_face(self):
        shape = util.boss_circle_solid()
        data = core.tessellate(shape, 2.0)
        top = [i for i, f in enumerate(shape.Faces)
               if f.Surface.__class__.__name__ == "Plane" and abs(f.CenterOfMass.z - 30.0) < 1e-6]
        self.assertEqual(len(top), 1)
        region = core.region_of(data, ["Face%d" % (top[0] + 1)])
        self.assertGreater(len(region), 20)
        for v in region:
            x, y, z = data.points[v]
            self.assertAlmostEqual(z, 30.0, places=6)
            self.assertLessEqual(math.hypot(x - 30.0, y - 20.0), 8.0 + 1e-5)
        self.assertEqual(region, sorted(set(region)))
        self.assertIsNone(core.region_of(data, []))

    def test_bad_selections_are_clear_errors(self):
        data = core.tessellate(util.boss_circle_solid(), 4.0)
        with self.assertRaisesRegex(core.InputError, "Face99 does not exist"):
            core.region_of(data, ["Face99"])
        with self.assertRaisesRegex(core.InputError, "Edge1"):
            core.region_of(data, ["Edge1"])
        mesh_data = core.MeshData(data.points, data.triangles)
        with self.assertRaisesRegex(core.InputError, "is a mesh"):
            core.region_of(mesh_data, ["Face1"])
        self.assertEqual(core.region_of(mesh_data, ["Facet0"]), sorted(data.triangles[0]))

    # -- results from the real library -------------------------------------------

    def check_group(self, group, source, n_points, n_facets):
        report = json.loads(group.ReportJson)
        self.assertEqual(report["schema"], "shape-terra/report/v1")
        self.assertEqual(report["input"]["vertices"], n_points)
        self.assertEqual(report["input"]["faces"], n_facets)
        self.assertIs(group.Source, source)
        self.assertEqual(group.FeatureCount, len(report["features"]))
        mesh = group.AnalysedMesh
        self.assertIn(mesh, group.Group)
        self.assertEqual(mesh.Mesh.CountPoints, n_points)
        self.assertEqual(mesh.Mesh.CountFacets, n_facets)
        self.assertEqual(len(mesh.FaceColors), n_facets)
        feats = [o for o in group.Group if hasattr(o, "Kind")]
        self.assertEqual(len(feats), len(report["features"]))
        for o, f in zip(feats, report["features"]):
            self.assertEqual(o.Kind, f["kind"])
            self.assertAlmostEqual(o.Height.Value, f["height"], places=6)
            self.assertEqual(list(o.Vertices), f["vertices"])
        sheet = group.Table
        self.assertEqual(sheet.get("A1"), "Id")
        self.assertEqual(sheet.get("B1"), "Kind")
        # one row per feature, nothing below
        self.assertEqual(sheet.getContents("B%d" % (len(feats) + 2)), "")
        return report

    def test_recognize_a_solid_builds_the_result_group(self):
        part = util.add_part(self.doc, util.boss_circle_solid())
        group = core.recognize(part, max_length=4.0, eigenpairs=40, similarity=0.9)
        data = core.tessellate(part.Shape, 4.0)
        report = self.check_group(group, part, len(data.points), len(data.triangles))
        self.assertEqual(report["params"]["eigenpairs"], 40)
        self.assertAlmostEqual(report["params"]["similarity"], 0.9)
        self.assertAlmostEqual(group.MaxLength.Value, 4.0)

    def test_recognize_a_mesh_builds_the_result_group(self):
        path = util.fixture("block_top/boss_circle.raw.ply")
        mesh = util.add_mesh(self.doc, path)
        group = core.recognize(mesh)
        truth = util.load_truth("block_top/boss_circle.raw.truth.json")
        report = self.check_group(group, mesh, truth["mesh_info"]["vertices"], truth["mesh_info"]["triangles"])
        self.assertEqual(report["params"]["eigenpairs"], core.load_library().defaults()["eigenpairs"])

    def test_blends_drafts_hosts_and_parents_reach_the_feature_objects(self):
        """report-v1's optional fields become properties: a chamfered counterbore and the
        hole in its floor (parent), measured against the fixture's truth."""
        mesh = util.add_mesh(self.doc, util.fixture("chamfer/counterbore_chamfer.raw.ply"))
        group = core.recognize(mesh, skip_heat=True)
        truth = util.load_truth("chamfer/counterbore_chamfer.raw.truth.json")
        feats = {o.FeatureId: o for o in group.Group if hasattr(o, "Kind")}
        self.assertEqual(len(feats), len(truth["features"]))
        by_height = {round(o.Height.Value): o for o in feats.values()}
        bore, hole = by_height[5], by_height[8]
        self.assertEqual(bore.Host, "plane")
        self.assertEqual(hole.Parent, bore.FeatureId)
        self.assertEqual(bore.Parent, -1)
        self.assertAlmostEqual(bore.Draft.Value, 0.0, places=6)
        true_blend = truth["features"][0]["blends"][0]
        self.assertEqual(len(bore.Blends), 1)
        edge, kind, size = bore.Blends[0].split()
        self.assertEqual((edge, kind), (true_blend["edge"], true_blend["kind"]))
        self.assertAlmostEqual(float(size), true_blend["size"], delta=0.1 * true_blend["size"])
        self.assertEqual(list(hole.Blends), [])

    def test_the_scripting_entry_is_the_package_function(self):
        import freecad.shape_terra as st

        mesh = util.add_mesh(self.doc, util.fixture("block_top/boss_circle.raw.ply"))
        group = st.recognize(mesh, similarity=0.8)
        self.assertAlmostEqual(json.loads(group.ReportJson)["params"]["similarity"], 0.8)

    def test_a_face_selection_is_passed_as_the_region(self):
        shape = util.boss_circle_solid()
        part = util.add_part(self.doc, shape)
        top = [i for i, f in enumerate(shape.Faces) if abs(f.CenterOfMass.z - 30.0) < 1e-6][0]
        group = core.recognize(part, faces=["Face%d" % (top + 1)], max_length=4.0)
        report = json.loads(group.ReportJson)
        self.assertEqual(report["params"]["region_vertices"], len(group.Region))
        self.assertGreater(len(group.Region), 0)
        for v in group.Region:
            self.assertAlmostEqual(group.AnalysedMesh.Mesh.Points[v].z, 30.0, places=6)

    def test_results_are_one_undoable_transaction(self):
        part = util.add_part(self.doc, util.boss_circle_solid())
        before = object_names(self.doc)
        undo_before = self.doc.UndoCount
        group = core.recognize(part, max_length=4.0)
        self.assertEqual(self.doc.UndoCount, undo_before + 1)
        self.assertIn("Shape Terra", self.doc.UndoNames[0])
        self.assertGreater(len(object_names(self.doc)), len(before) + 2)  # group, mesh, table
        self.doc.undo()
        self.assertEqual(object_names(self.doc), before)
        self.doc.redo()
        self.assertIn(group.Name, object_names(self.doc))

    def test_the_preference_setting_locates_the_library(self):
        """With SHAPE_TERRA_LIB unset, the path stored in the preferences is used (before the
        copy next to the add-on)."""
        import os

        lib_path = binding.find_library()  # what the test run was given
        saved_env = os.environ.pop(binding.ENV_VAR, None)
        params = App.ParamGet(core.PREF_PATH)
        saved_pref = params.GetString("LibraryPath", "")
        try:
            params.SetString("LibraryPath", lib_path)
            self.assertEqual(core.load_library().path, os.path.realpath(lib_path))
            params.SetString("LibraryPath", "/nonexistent/libshape_terra.so")
            bundled = os.path.join(binding.BUNDLED_DIR, binding.LIB_NAME)
            if os.path.isfile(bundled):
                self.assertEqual(core.load_library().path, os.path.realpath(bundled))
            else:
                with self.assertRaisesRegex(binding.LibraryNotFoundError, "/nonexistent/libshape_terra.so"):
                    core.load_library()
        finally:
            params.SetString("LibraryPath", saved_pref)
            if saved_env is not None:
                os.environ[binding.ENV_VAR] = saved_env

    # -- parameters from the library ---------------------------------------------

    def test_every_library_parameter_is_a_keyword_of_recognize(self):
        """The names recognize() takes are the library's own list: each one, given its default,
        is accepted; eigen_tol (refused while the list was kept by hand) reaches the report."""
        lib = core.load_library()
        defaults = lib.defaults()
        for name in ("eigen_tol", "similarity_levels", "intrinsic_delaunay", "planar_tolerance_deg"):
            self.assertIn(name, defaults)
        for name, value in defaults.items():
            p = core.make_params(**{name: value})
            if value is not None:  # None means "the library's default" (edge_length: auto)
                self.assertEqual(p.values[name], value)
        mesh = util.add_mesh(self.doc, util.fixture("block_top/boss_circle.raw.ply"))
        group = core.recognize(mesh, eigen_tol=1e-4, similarity_levels=[0.8, 0.9], skip_heat=True)
        report = json.loads(group.ReportJson)
        self.assertEqual(report["params"]["eigen_tol"], 1e-4)
        self.assertEqual(report["params"]["similarity_levels"], [0.8, 0.9])
        # the library has no unit parameter: it reports mm, the unit of FreeCAD documents
        self.assertEqual(report["input"]["units"], core.DOCUMENT_UNITS)
        self.assertEqual("units" in p.values, "units" in defaults)

    # -- faces of the solid ------------------------------------------------------

    def faces_where(self, shape, pred):
        return {"Face%d" % (i + 1) for i, f in enumerate(shape.Faces) if pred(f)}

    def test_source_faces_of_a_boss_are_its_wall_and_top(self):
        """On a FreeCAD-built solid (the boss_circle fixture's part), the boss's SourceFaces are
        exactly the cylinder of radius 8 and the plane at its top (z 30, normal +z), by
        geometry; the block's top face, which hosts it, is not one."""
        part = util.add_part(self.doc, util.boss_circle_solid(), "Boss")
        group = core.recognize(part, max_length=2.0, skip_heat=True)
        feats = [o for o in group.Group if hasattr(o, "Kind")]
        self.assertEqual([o.Kind for o in feats], ["protrusion"])
        boss = feats[0]
        shape = part.Shape
        want = self.faces_where(
            shape, lambda f: f.Surface.__class__.__name__ == "Cylinder" and abs(f.Surface.Radius - 8.0) < 1e-6
        ) | self.faces_where(
            shape, lambda f: f.Surface.__class__.__name__ == "Plane"
            and abs(f.BoundBox.ZMin - 30.0) < 1e-6 and abs(f.BoundBox.ZMax - 30.0) < 1e-6
            and f.normalAt(0, 0).z > 0.999
        )
        self.assertEqual(len(want), 2)
        self.assertEqual(len(boss.SourceFaces), 1)
        linked, subs = boss.SourceFaces[0]
        self.assertIs(linked, part)
        self.assertEqual(set(subs), want)
        self.assertEqual(core.source_face_names(boss), sorted(want, key=lambda n: int(n[4:])))
        # every facet of the feature is on one of these faces, and the facets are the
        # triangles whose corners are all feature vertices
        data = core.tessellate(shape, 2.0)
        vs = set(boss.Vertices)
        self.assertEqual(list(boss.Facets), [i for i, t in enumerate(data.triangles) if set(t) <= vs])
        self.assertEqual({"Face%d" % (data.facet_faces[i] + 1) for i in boss.Facets}, want)

    def test_source_faces_of_a_pocket_are_its_walls_and_floor(self):
        part = util.add_part(self.doc, util.pocket_rect_solid(), "Pocket")
        group = core.recognize(part, max_length=2.0, skip_heat=True)
        feats = [o for o in group.Group if hasattr(o, "Kind")]
        self.assertEqual([o.Kind for o in feats], ["pocket"])
        shape = part.Shape
        inside = lambda f: (f.BoundBox.XMin >= 18 - 1e-6 and f.BoundBox.XMax <= 42 + 1e-6
                            and f.BoundBox.YMin >= 13 - 1e-6 and f.BoundBox.YMax <= 27 + 1e-6)
        walls = self.faces_where(shape, lambda f: inside(f) and abs(f.normalAt(0, 0).z) < 1e-6)
        floor = self.faces_where(shape, lambda f: inside(f) and abs(f.BoundBox.ZMax - 12.0) < 1e-6
                                 and abs(f.BoundBox.ZMin - 12.0) < 1e-6)
        self.assertEqual((len(walls), len(floor)), (4, 1))
        self.assertEqual(set(core.source_face_names(feats[0])), walls | floor)

    def test_a_mesh_feature_has_facets_but_no_source_faces(self):
        mesh = util.add_mesh(self.doc, util.fixture("block_top/boss_circle.raw.ply"))
        group = core.recognize(mesh, skip_heat=True)
        o = [o for o in group.Group if hasattr(o, "Kind")][0]
        self.assertFalse(hasattr(o, "SourceFaces"))
        self.assertEqual(core.source_face_names(o), [])
        tris = mesh.Mesh.Topology[1]
        vs = set(o.Vertices)
        self.assertEqual(list(o.Facets), [i for i, t in enumerate(tris) if set(t) <= vs])
        self.assertGreater(len(o.Facets), 0)

    # -- export --------------------------------------------------------------------

    def test_export_json_is_the_librarys_report_and_csv_one_row_per_feature(self):
        import csv
        import os
        import tempfile

        mesh = util.add_mesh(self.doc, util.fixture("combo/two_pockets_boss.uniform2.ply"))
        group = core.recognize(mesh, skip_heat=True)
        report = json.loads(group.ReportJson)
        self.assertGreaterEqual(len(report["features"]), 2)
        d = tempfile.mkdtemp()
        jp, cp = os.path.join(d, "r.json"), os.path.join(d, "r.csv")
        core.export_json(group, jp)
        with open(jp) as fh:
            self.assertEqual(json.load(fh), report)
        core.export_csv(group, cp)
        with open(cp, newline="") as fh:
            rows = list(csv.DictReader(fh))
        self.assertEqual(len(rows), len(report["features"]))
        for row, f in zip(rows, report["features"]):
            self.assertEqual(int(row["id"]), f["id"])
            self.assertEqual(row["kind"], f["kind"])
            self.assertAlmostEqual(float(row["height"]), f["height"], places=6)
            self.assertAlmostEqual(float(row["direction_z"]), f["direction"][2], places=6)
            self.assertEqual(row["profile"], f["cross_section"]["shape"])
            self.assertEqual(int(row["vertex_count"]), len(f["vertices"]))
            for k, v in f["cross_section"]["dimensions"].items():
                self.assertIn("%s=%.4g" % (k, v), row["dimensions"])
        # a filtered, reordered export: the rows asked for, in that order
        ids = [f["id"] for f in report["features"]][::-1][:1]
        core.export_csv(group, cp, ids)
        with open(cp, newline="") as fh:
            self.assertEqual([int(r["id"]) for r in csv.DictReader(fh)], ids)

    # -- errors --------------------------------------------------------------------

    def assert_unchanged_after(self, exc, regex, fn):
        before = object_names(self.doc)
        undo = self.doc.UndoCount
        with self.assertRaisesRegex(exc, regex):
            fn()
        self.assertEqual(object_names(self.doc), before)
        self.assertEqual(self.doc.UndoCount, undo)

    def test_library_errors_are_clear_messages_and_change_nothing(self):
        part = util.add_part(self.doc, util.boss_circle_solid())
        self.assert_unchanged_after(
            binding.ShapeTerraError, "similarity", lambda: core.recognize(part, max_length=4.0, similarity=5.0)
        )
        self.assert_unchanged_after(
            binding.ShapeTerraError, "eigenpairs", lambda: core.recognize(part, max_length=4.0, eigenpairs=0)
        )
        self.assert_unchanged_after(
            binding.ShapeTerraError, "t_min", lambda: core.recognize(part, max_length=4.0, t_min=2.0, t_max=1.0)
        )

    def test_bad_inputs_are_clear_messages(self):
        import Part

        wire = util.add_part(self.doc, Part.makeLine(App.Vector(0, 0, 0), App.Vector(1, 0, 0)), "Wire")
        self.assert_unchanged_after(core.InputError, "neither a Mesh feature nor", lambda: core.recognize(wire))
        part = util.add_part(self.doc, util.boss_circle_solid())
        self.assert_unchanged_after(TypeError, "unknown Shape Terra parameter", lambda: core.recognize(part, simlarity=0.8))
        self.assert_unchanged_after(core.InputError, "must be positive", lambda: core.recognize(part, max_length=0.0))
        self.assert_unchanged_after(core.InputError, "Face42", lambda: core.recognize(part, faces=["Face42"], max_length=4.0))

    def test_an_empty_mesh_is_a_library_error(self):
        import Mesh

        m = self.doc.addObject("Mesh::Feature", "Empty")
        m.Mesh = Mesh.Mesh()
        self.assert_unchanged_after(binding.ShapeTerraError, ".", lambda: core.recognize(m))

    def test_a_cancelled_run_changes_nothing(self):
        mesh = util.add_mesh(self.doc, util.fixture("block_top/boss_circle.raw.ply"))
        ev = threading.Event()
        ev.set()
        self.assert_unchanged_after(binding.CancelledError, ".", lambda: core.recognize(mesh, cancel=ev))
        self.assert_unchanged_after(binding.CancelledError, ".", lambda: core.recognize(mesh, progress=lambda s, f: False))

    def test_the_worker_thread_reports_errors_instead_of_raising(self):
        data = core.MeshData([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)], [(0, 1, 7)])
        job = core.Job(data, binding.Params())
        job.start()
        self.assertTrue(job.wait(30))
        self.assertIsNone(job.report)
        self.assertIsInstance(job.error, binding.ShapeTerraError)
        self.assertIn(job.error.status_name, ("ST_ERR_INVALID_MESH", "ST_ERR_INVALID_ARGUMENT"))
        self.assertIn("7", job.error.message)

    # -- result objects from a report with features ------------------------------

    def test_feature_objects_carry_the_report(self):
        """build_results on a report-v1 document with two features (the library does not find
        features yet): every field lands in the right property, colour and table cell."""
        data = core.tessellate(util.boss_circle_solid(), 4.0)
        part = util.add_part(self.doc, util.boss_circle_solid())
        boss = [i for i, p in enumerate(data.points) if p[2] > 20.0 + 1e-9]
        floor = [i for i, p in enumerate(data.points) if p[2] < 1e-9]
        report = {
            "schema": "shape-terra/report/v1",
            "input": {"path": "", "vertices": len(data.points), "faces": len(data.triangles), "units": "mm"},
            "params": {},
            "features": [
                {"id": 0, "kind": "protrusion", "through": False, "direction": [0.0, 0.0, 1.0], "height": 10.0,
                 "centroid": [30.0, 20.0, 26.0], "base_point": [30.0, 20.0, 20.0],
                 "cross_section": {"shape": "circle", "area": 201.06, "dimensions": {"radius": 8.0},
                                   "outline": [[38.0, 20.0, 20.0], [30.0, 28.0, 20.0], [22.0, 20.0, 20.0]]},
                 "vertices": boss, "confidence": 0.9},
                {"id": 1, "kind": "pocket", "through": True, "direction": [0.0, 0.0, -1.0], "height": 20.0,
                 "centroid": [30.0, 20.0, 0.0], "base_point": [30.0, 20.0, 0.0],
                 "cross_section": {"shape": "rectangle", "area": 2400.0, "dimensions": {"width": 40.0, "length": 60.0, "angle_deg": 0.0},
                                   "outline": []},
                 "vertices": floor, "confidence": 0.5, "class": "hole",
                 "hole": {"type": "counterbore", "diameter": 6.6, "depth": 20.0, "bottom": "through",
                          "counterbore": {"diameter": 11.0, "depth": 6.5}, "standard": "M6 clearance (medium)"}},
                {"id": 2, "kind": "pocket", "through": False, "direction": [0.0, 0.0, 1.0], "height": 4.0,
                 "centroid": [0.0, 20.0, 20.0], "base_point": [0.0, 20.0, 20.0],
                 "cross_section": {"shape": "rectangle", "area": 40.0, "dimensions": {"width": 4.0, "length": 10.0},
                                   "outline": []},
                 "vertices": [], "confidence": 0.7, "class": "slot", "open_ends": 1},
            ],
            "leftover": [],
            "timings_ms": {},
        }
        group = core.build_results(self.doc, part, data, report, 4.0, None)
        f0, f1, f2 = [o for o in group.Group if hasattr(o, "Kind")]
        self.assertEqual((f0.Kind, f0.Profile, f0.Through, f0.FeatureId), ("protrusion", "circle", False, 0))
        self.assertEqual((f1.Kind, f1.Profile, f1.Through), ("pocket", "rectangle", True))
        self.assertEqual(f0.Direction, App.Vector(0, 0, 1))
        self.assertEqual(f1.Direction, App.Vector(0, 0, -1))
        self.assertAlmostEqual(f0.Height.Value, 10.0)
        self.assertAlmostEqual(f0.Area.Value, 201.06)
        self.assertEqual(float(f0.Dimensions["radius"]), 8.0)
        self.assertEqual(float(f1.Dimensions["width"]), 40.0)
        self.assertEqual(list(f0.Vertices), boss)
        self.assertEqual(f0.VertexCount, len(boss))
        self.assertEqual(f0.BasePoint, App.Vector(30, 20, 20))
        self.assertAlmostEqual(f0.Confidence, 0.9)
        # the protrusion's arrow runs from the base point up past the tip (z 20 -> 30 + head)
        bb = f0.Shape.BoundBox
        self.assertAlmostEqual(bb.ZMin, 20.0, places=6)
        self.assertGreater(bb.ZMax, 30.0 + 5.0)  # continued past the tip by half the height
        self.assertAlmostEqual(bb.XMin, 22.0, places=6)  # the outline polygon
        # the pocket's arrow runs from its floor (0 - 20 along -z = z 20) to its opening at z 0
        bb1 = f1.Shape.BoundBox
        self.assertAlmostEqual(bb1.ZMax, 20.0, places=6)
        self.assertLess(bb1.ZMin, 0.0)
        # triangles with all corners on the boss are red (feature 0), on the floor feature 1's,
        # the others grey
        colors = group.AnalysedMesh.FaceColors
        bs, fs = set(boss), set(floor)
        for t, c in zip(data.triangles, colors):
            want = core.feature_color(0) if set(t) <= bs else core.feature_color(1) if set(t) <= fs else None
            if want is None:
                want = core.LEFTOVER_COLOR
            self.assertEqual(tuple(round(x, 3) for x in c[:3]), tuple(round(x, 3) for x in want))
        # report-v1's machining fields: given on features 1 and 2, absent on 0
        self.assertEqual((f0.Class, f0.OpenEnds, f0.HoleType), ("", -1, ""))
        self.assertFalse(hasattr(f0, "HoleDiameter"))
        self.assertEqual((f1.Class, f1.OpenEnds, f1.HoleType), ("hole", -1, "counterbore"))
        self.assertAlmostEqual(f1.HoleDiameter.Value, 6.6)
        self.assertAlmostEqual(f1.HoleDepth.Value, 20.0)
        self.assertEqual((f1.HoleBottom, f1.HoleStandard), ("through", "M6 clearance (medium)"))
        self.assertEqual((f2.Class, f2.OpenEnds, f2.HoleType), ("slot", 1, ""))
        sheet = group.Table
        self.assertEqual(sheet.get("B2"), "protrusion")
        self.assertEqual(sheet.get("B3"), "pocket")
        # the Class column: the kind where the report gives no class, a hole with its type
        self.assertEqual(sheet.get("C1"), "Class")
        self.assertEqual(sheet.get("C2"), "protrusion")
        self.assertEqual(sheet.get("C3"), "hole (counterbore)")
        self.assertEqual(sheet.get("C4"), "slot (1 open end)")
        self.assertEqual(sheet.get("D3"), "yes")
        self.assertAlmostEqual(float(sheet.get("H2")), 10.0)
        self.assertEqual(sheet.get("I2"), "circle")
        self.assertEqual(sheet.get("K2"), "radius=8")
        self.assertEqual(int(sheet.get("L2")), len(boss))
        self.assertEqual(group.FeatureCount, 3)
        # the task panel's results table and the CSV export show the same
        heads = [h for h, _ in core.RESULT_COLUMNS]
        get = dict(core.RESULT_COLUMNS)["Class"]
        self.assertEqual(heads[:3], ["Id", "Kind", "Class"])
        self.assertEqual([get(f) for f in report["features"]], ["protrusion", "hole (counterbore)", "slot (1 open end)"])
        csv_cols = dict(core.CSV_COLUMNS)
        self.assertEqual(
            [(csv_cols["class"](f, None), csv_cols["open_ends"](f, None), csv_cols["hole_type"](f, None))
             for f in report["features"]],
            [("", "", ""), ("hole", "", "counterbore"), ("slot", 1, "")],
        )


if __name__ == "__main__":
    unittest.main()
