"""CAM hand-off: Path drilling operations from the recognized round holes of a solid.

Built on FreeCAD 0.20's Path workbench as installed (``Mod/Path/PathScripts``):
``PathJob.Create(name, [model])`` makes a job whose Model holds a clone of the solid (same face
names), ``PathDrilling.Create(name, parentJob=job)`` a drilling operation, whose
``Proxy.addBase(op, solid, "FaceN")`` maps the solid to the job's clone, and whose
``StartDepth`` / ``FinalDepth`` are plain properties once their set-up sheet expressions are
cleared. Drilling runs along the job's Z: a hole is drilled when its axis is vertical.

One drilling operation per (diameter, start depth, final depth): a drilling operation has one
tool and one pair of depths. Each gets the hole's cylindrical wall from ``SourceFaces`` as its
base geometry (one face per hole: Path drills every base face it is given, so a floor or a
second half of a split wall would drill the hole twice), its depths from the report (start at
the opening, final at the floor: the opening minus the depth), and a tool controller with a
drill of the hole's diameter (an existing one of the job when its diameter matches, else a new
one from Path's own ``drill.fcstd`` tool shape).
"""

import FreeCAD as App

from . import core

#: Two hole diameters closer than this (mm) share a tool and an operation.
DIAMETER_TOLERANCE = 1e-3
#: Depths closer than this (mm) share an operation.
DEPTH_TOLERANCE = 1e-3
#: A hole is drilled when its axis is this close to Z (|direction.z|).
VERTICAL = 0.9999
#: A cylindrical face is a hole's wall when its radius is within this fraction of the report's.
RADIUS_TOLERANCE = 0.02


class CamError(core.InputError):
    """No drilling operation can be made (no solid, no round hole, Path missing...)."""


class Hole:
    """A recognized round hole as Path needs it: feature object, diameter, depths, wall face."""

    def __init__(self, feature, diameter, start, final, face):
        self.feature = feature
        self.diameter = diameter
        self.start = start
        self.final = final
        self.face = face

    def __repr__(self):
        return "Hole(feature %d, d %.4g, z %.4g -> %.4g, %s)" % (
            self.feature.FeatureId, self.diameter, self.start, self.final, self.face)


def round_holes(group):
    """(holes, skipped) of a result group: the circle pockets that a 3-axis drill can make,
    and (feature object, reason) for the other circle pockets."""
    source = group.Source
    if core.solid_shape_of(source) is None:
        raise CamError("%s is not a solid: drilling needs its faces (a mesh has none)" % source.Label)
    shape = source.Shape
    holes, skipped = [], []
    for fid, o in sorted(core.feature_objects(group).items()):
        if o.Kind != "pocket" or o.Profile != "circle":
            continue
        try:
            radius = float(o.Dimensions["radius"])
        except (KeyError, ValueError):
            skipped.append((o, "no radius in the report"))
            continue
        d = o.Direction
        if abs(d.z) < VERTICAL:
            skipped.append((o, "axis (%.3f, %.3f, %.3f) is not vertical" % (d.x, d.y, d.z)))
            continue
        if d.z < 0 and not o.Through:
            skipped.append((o, "opens downwards"))
            continue
        # a pocket runs from its floor (base - d * h) to its opening (base); for a through
        # hole the sign of d is arbitrary: the top end is the start
        base, h = o.BasePoint, o.Height.Value
        ends = (base.z, base.z - d.z * h)
        wall = None
        for name in core.source_face_names(o):
            face = shape.getElement(name)
            surf = face.Surface
            if (surf.__class__.__name__ == "Cylinder" and abs(abs(surf.Axis.z) - 1.0) < 1e-6
                    and abs(surf.Radius - radius) <= RADIUS_TOLERANCE * radius):
                wall = name
                break
        if wall is None:
            skipped.append((o, "no cylindrical wall of radius %.4g among its faces" % radius))
            continue
        holes.append(Hole(o, 2.0 * radius, max(ends), min(ends), wall))
    return holes, skipped


def _groups(holes):
    out = []
    for h in holes:
        for g in out:
            k = g[0]
            if (abs(k.diameter - h.diameter) <= DIAMETER_TOLERANCE and abs(k.start - h.start) <= DEPTH_TOLERANCE
                    and abs(k.final - h.final) <= DEPTH_TOLERANCE):
                g.append(h)
                break
        else:
            out.append([h])
    return out


def jobs_of(doc):
    """The Path jobs of ``doc``."""
    return [o for o in doc.Objects if o.Name.startswith("Job") and hasattr(o, "Operations") and hasattr(o, "Model")]


def _drill_controller(job, diameter):
    import PathScripts.PathToolBit as PathToolBit
    import PathScripts.PathToolController as PathToolController

    for tc in job.Tools.Group:
        tool = getattr(tc, "Tool", None)
        d = getattr(tool, "Diameter", None)
        if d is not None and abs(float(getattr(d, "Value", d)) - diameter) <= DIAMETER_TOLERANCE \
                and "drill" in str(getattr(tool, "ShapeName", getattr(tool, "BitShape", ""))).lower():
            return tc
    label = "%.4g mm Drill" % diameter
    bit = PathToolBit.Factory.CreateFromAttrs(
        {"name": label, "shape": "drill.fcstd",
         "parameter": {"Diameter": "%.6g mm" % diameter, "Length": "50 mm", "TipAngle": "118 deg"}},
        "ToolBit",
    )
    if bit.ViewObject is not None:
        bit.ViewObject.Visibility = False
    tc = PathToolController.Create("TC: %s" % label, bit, job.Proxy.nextToolNumber())
    job.Proxy.addToolController(tc)
    return tc


def _create_drilling(PathDrilling, job, tc):
    """PathDrilling.Create, less its search for every hole of the model (we give the holes;
    and with a parent job it fails in 0.20: the op's model is not set yet), with ``tc`` as the
    tool controller: Path 0.20 picks one itself (PathUtils.findToolController), and with several
    in the job it asks in a modal dialog, or fails headless (an unbound local)."""
    import PathScripts.PathUtils as PathUtils

    saved = PathUtils.findToolController
    PathUtils.findToolController = lambda obj, proxy, name=None: tc
    try:
        obj = job.Document.addObject("Path::FeaturePython", "ShapeTerraDrilling")
        # "Drilling" is the operation's name in the job's set-up sheet, as the GUI command gives it
        obj.Proxy = PathDrilling.ObjectDrilling(obj, "Drilling", job)
        return obj
    finally:
        PathUtils.findToolController = saved


def make_drilling(group, job=None):
    """Makes the drilling operations of the round holes of ``group`` (a result group of a
    solid) in ``job`` (a Path job, or None: a new job on the solid), in one undoable
    transaction. Returns (job, operations, skipped); raises CamError when there is nothing to
    drill, leaving the document unchanged."""
    doc = group.Document
    holes, skipped = round_holes(group)
    if not holes:
        why = "; ".join("feature %d: %s" % (o.FeatureId, r) for o, r in skipped)
        raise CamError("no round hole to drill in %s%s" % (group.Label, " (%s)" % why if why else ""))
    try:
        import PathScripts.PathDrilling as PathDrilling
        import PathScripts.PathJob as PathJob
    except ImportError as e:
        raise CamError("the Path workbench is not available: %s" % e)
    source = group.Source
    App.setActiveDocument(doc.Name)  # Path creates its objects in the active document
    doc.openTransaction("Shape Terra: drilling")
    try:
        if job is None:
            job = PathJob.Create("Job", [source])
            _job_view(job)
        elif job.Proxy.resourceClone(job, source) is None:
            raise CamError("%s does not machine %s: pick its job or none (a new job)" % (job.Label, source.Label))
        ops = []
        for holes_ in _groups(holes):
            h0 = holes_[0]
            tc = _drill_controller(job, h0.diameter)
            op = _create_drilling(PathDrilling, job, tc)
            op.Label = "Drill %.4g mm, %.4g mm deep (Shape Terra)" % (h0.diameter, h0.start - h0.final)
            op.ToolController = tc
            op.Base = []
            op.Disabled = []
            for h in holes_:
                op.Proxy.addBase(op, source, h.face)
            for prop, value in (("StartDepth", h0.start), ("FinalDepth", h0.final)):
                op.setExpression(prop, None)
                setattr(op, prop, value)
            op.addProperty("App::PropertyIntegerList", "ShapeTerraFeatures", "Shape Terra",
                           "Ids of the recognized holes drilled here")
            op.ShapeTerraFeatures = [h.feature.FeatureId for h in holes_]
            op.addProperty("App::PropertyLength", "ShapeTerraDiameter", "Shape Terra", "Diameter of the holes (report)")
            op.ShapeTerraDiameter = h0.diameter
            op.addProperty("App::PropertyLink", "ShapeTerraResults", "Shape Terra", "The recognition results")
            op.ShapeTerraResults = group
            _op_view(op)
            ops.append(op)
        doc.recompute()
        doc.commitTransaction()
    except Exception:
        doc.abortTransaction()
        raise
    return job, ops, skipped


def _job_view(job):
    if not App.GuiUp or job.ViewObject is None:
        return
    try:
        import PathScripts.PathJobGui as PathJobGui

        job.ViewObject.Proxy = PathJobGui.ViewProvider(job.ViewObject)
        job.ViewObject.addExtension("Gui::ViewProviderGroupExtensionPython")
        job.ViewObject.Proxy.deleteOnReject = False
    except Exception as e:
        App.Console.PrintWarning("Shape Terra: the new job has no Path view provider: %s\n" % e)


def _op_view(op):
    if not App.GuiUp or op.ViewObject is None:
        return
    try:
        import PathScripts.PathDrillingGui as PathDrillingGui
        import PathScripts.PathOpGui as PathOpGui

        op.ViewObject.Proxy = PathOpGui.ViewProvider(op.ViewObject, PathDrillingGui.Command.res)
    except Exception as e:
        App.Console.PrintWarning("Shape Terra: the drilling operation has no Path view provider: %s\n" % e)
