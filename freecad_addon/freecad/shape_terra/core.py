"""Document-level logic of the add-on, usable headless (``freecadcmd``) and from the GUI.

The pipeline of one run:

1. :func:`mesh_data_of` turns the selected object into a :class:`MeshData`: a Mesh feature's
   own triangles, or a solid tessellated face by face with ``MeshPart.meshFromShape`` at a
   maximum edge length (default 2 mm), so every triangle knows the CAD face it came from;
2. :func:`region_of` turns a face selection into the vertex indices of the region of interest;
3. :class:`Job` runs the library (``binding.py``) in a worker thread with progress and cancel;
4. :func:`build_results` writes the result group into the document in one transaction.

:func:`recognize` chains the four for scripts and tests.
"""

import json
import re
import threading

import FreeCAD as App

from shape_terra import binding

#: Where the add-on's preferences live (the library path, the last parameters).
PREF_PATH = "User parameter:BaseApp/Preferences/Mod/ShapeTerra"

#: Default maximum edge length of the tessellation of solids, in mm.
DEFAULT_MAX_LENGTH = 2.0

#: The length unit of FreeCAD documents, the unit the report must be in.
DOCUMENT_UNITS = "mm"

#: A CAD face belongs to a feature when at least this fraction of its tessellated area lies
#: in triangles whose three corners are all feature vertices (see :func:`source_face_indices`).
SOURCE_FACE_FRACTION = 0.5

#: Colour of mesh triangles that belong to no feature.
LEFTOVER_COLOR = (0.78, 0.78, 0.78)

#: Distinct feature colours (RGB in [0, 1]); feature i gets PALETTE[i % len(PALETTE)].
PALETTE = (
    (0.90, 0.10, 0.10), (0.10, 0.45, 0.90), (0.15, 0.70, 0.20), (0.95, 0.60, 0.05),
    (0.60, 0.20, 0.75), (0.05, 0.75, 0.75), (0.90, 0.30, 0.60), (0.55, 0.40, 0.15),
    (0.45, 0.60, 0.05), (0.20, 0.20, 0.55), (0.95, 0.85, 0.15), (0.50, 0.05, 0.10),
)


class InputError(binding.ShapeTerraError):
    """The object or selection cannot be analysed (no mesh, no solid, a bad face name...)."""


def feature_color(index):
    """The display colour of feature ``index``."""
    return PALETTE[index % len(PALETTE)]


def library_preference():
    """The library path stored in the preferences ('' when unset)."""
    return App.ParamGet(PREF_PATH).GetString("LibraryPath", "")


def load_library():
    """The library, looked up as binding.find_library describes (env, preference, bundled)."""
    return binding.load(library_preference() or None)


# -- geometry in ------------------------------------------------------------------------


class MeshData:
    """A triangle mesh as plain lists, plus where each triangle came from.

    ``points``: list of (x, y, z) in document coordinates (mm); ``triangles``: list of
    (a, b, c) zero-based indices; ``facet_faces``: for a tessellated solid, the zero-based index
    of the CAD face of each triangle (``None`` for a Mesh feature).
    """

    def __init__(self, points, triangles, facet_faces=None):
        self.points = points
        self.triangles = triangles
        self.facet_faces = facet_faces

    def flat_xyz(self):
        """x0, y0, z0, x1, ... as one list (what st_mesh_from_arrays takes)."""
        return [c for p in self.points for c in p]

    def flat_triangles(self):
        """a0, b0, c0, a1, ... as one list."""
        return [i for t in self.triangles for i in t]

    def to_mesh(self):
        """A FreeCAD ``Mesh.Mesh`` with exactly these points and triangles, in this order."""
        import Mesh

        return Mesh.Mesh(([App.Vector(*p) for p in self.points], [tuple(t) for t in self.triangles]))


def is_mesh_object(obj):
    """True for a Mesh feature (``Mesh::Feature`` and derived types)."""
    return obj is not None and obj.isDerivedFrom("Mesh::Feature")


def solid_shape_of(obj):
    """The shape of a Part/PartDesign object when it holds at least one solid, else None."""
    shape = getattr(obj, "Shape", None)
    if shape is None or shape.isNull():
        return None
    try:
        return shape if len(shape.Solids) > 0 else None
    except Exception:
        return None


def is_supported(obj):
    """True when the command can analyse ``obj``: a Mesh feature or an object with a solid."""
    return is_mesh_object(obj) or solid_shape_of(obj) is not None


def mesh_data_from_mesh(mesh):
    """MeshData of a ``Mesh.Mesh`` (its own vertex order, placement applied)."""
    pts, tris = mesh.Topology
    return MeshData([(p.x, p.y, p.z) for p in pts], [tuple(t) for t in tris])


def tessellate_steps(shape, max_length=DEFAULT_MAX_LENGTH):
    """Tessellates ``shape`` one face at a time: a generator that yields (done, total) after
    each face and returns the MeshData (``StopIteration.value``).

    Each face is meshed by ``MeshPart.meshFromShape(Shape=face, MaxLength=max_length)``; the
    face meshes are welded on exact coordinates (rounded to 1e-9 mm), which reproduces the
    whole-shape tessellation because neighbouring faces share their edge discretisation.
    Working face by face lets the GUI stay responsive and report progress, and tags every
    triangle with its CAD face for region selections.
    """
    import MeshPart

    if not (max_length > 0):
        raise InputError("the maximum edge length must be positive (got %r)" % (max_length,))
    faces = shape.Faces
    if not faces:
        raise InputError("the shape has no faces to tessellate")
    index = {}
    points = []
    triangles = []
    facet_faces = []
    for fi, face in enumerate(faces):
        fm = MeshPart.meshFromShape(Shape=face, MaxLength=float(max_length))
        pts, tris = fm.Topology
        ids = []
        for p in pts:
            key = (round(p.x, 9), round(p.y, 9), round(p.z, 9))
            i = index.get(key)
            if i is None:
                i = index[key] = len(points)
                points.append((p.x, p.y, p.z))
            ids.append(i)
        for a, b, c in tris:
            t = (ids[a], ids[b], ids[c])
            if len(set(t)) == 3:
                triangles.append(t)
                facet_faces.append(fi)
        yield fi + 1, len(faces)
    if not triangles:
        raise InputError("the tessellation produced no triangles (is the maximum edge length too large?)")
    return MeshData(points, triangles, facet_faces)


def tessellate(shape, max_length=DEFAULT_MAX_LENGTH, progress=None, cancel=None):
    """Runs :func:`tessellate_steps` to the end; ``progress(stage, fraction)`` is told after each
    face and ``cancel`` (an Event) is checked between faces."""
    gen = tessellate_steps(shape, max_length)
    while True:
        try:
            done, total = next(gen)
        except StopIteration as stop:
            return stop.value
        if progress is not None:
            progress("tessellate", done / total)
        if cancel is not None and cancel.is_set():
            raise binding.CancelledError("cancelled during the tessellation")


def mesh_data_of(obj, max_length=DEFAULT_MAX_LENGTH, progress=None, cancel=None):
    """MeshData of a Mesh feature or of a solid (tessellated)."""
    if is_mesh_object(obj):
        return mesh_data_from_mesh(obj.Mesh)
    shape = solid_shape_of(obj)
    if shape is None:
        raise InputError(
            "%s is neither a Mesh feature nor a Part/PartDesign object holding a solid" % getattr(obj, "Label", obj)
        )
    return tessellate(shape, max_length, progress, cancel)


_FACE_RE = re.compile(r"^Face(\d+)$")
_FACET_RE = re.compile(r"^Facet(\d+)$")


def region_of(data, subnames):
    """Vertex indices (sorted) of the triangles named by a selection's sub-element names.

    ``FaceN`` (1-based, as FreeCAD names CAD faces) selects the triangles tessellated from that
    face; ``FacetN`` (0-based, as FreeCAD names mesh facets) selects one mesh triangle. Returns
    ``None`` for an empty selection (analyse everything).
    """
    subnames = [s for s in (subnames or []) if s]
    if not subnames:
        return None
    wanted_faces = set()
    facets = set()
    for s in subnames:
        m = _FACE_RE.match(s)
        if m:
            if data.facet_faces is None:
                raise InputError("%s names a CAD face, but the object is a mesh" % s)
            n = int(m.group(1))
            if n < 1 or n > (max(data.facet_faces) + 1 if data.facet_faces else 0):
                raise InputError("%s does not exist on this shape" % s)
            wanted_faces.add(n - 1)
            continue
        m = _FACET_RE.match(s)
        if m:
            n = int(m.group(1))
            if n >= len(data.triangles):
                raise InputError("%s does not exist: the mesh has %d facets" % (s, len(data.triangles)))
            facets.add(n)
            continue
        raise InputError("cannot restrict the analysis to %r: select faces (FaceN) or facets (FacetN)" % s)
    if wanted_faces:
        facets.update(i for i, f in enumerate(data.facet_faces) if f in wanted_faces)
    verts = set()
    for i in facets:
        verts.update(data.triangles[i])
    return sorted(verts)


# -- the run ----------------------------------------------------------------------------


class Job:
    """One library run in a worker thread.

    The GUI polls :attr:`stage`, :attr:`fraction` and :meth:`done`; :meth:`cancel` makes the
    library stop at its next progress call. After :meth:`done`, exactly one of :attr:`report`
    and :attr:`error` is set (a cancelled run sets :attr:`error` to a CancelledError).
    """

    def __init__(self, data, params, library=None, progress=None, cancel=None):
        self.data = data
        self.params = params
        self.library = library
        self.stage = "starting"
        self.fraction = 0.0
        self.report = None
        self.error = None
        self._user_progress = progress
        self._cancel = cancel if cancel is not None else threading.Event()
        self._thread = None

    def _progress(self, stage, fraction):
        self.stage = stage
        self.fraction = fraction
        if self._user_progress is not None and self._user_progress(stage, fraction) is False:
            self._cancel.set()
        return not self._cancel.is_set()

    def run(self):
        """Runs in the calling thread (what the worker thread executes)."""
        try:
            lib = self.library or load_library()
            self.report = lib.recognize_arrays(
                self.data.flat_xyz(), self.data.flat_triangles(), self.params, self._progress, self._cancel
            )
        except Exception as e:  # every failure becomes a message, never a crash
            self.error = e

    def start(self):
        """Starts the worker thread (daemon: a stuck library never blocks FreeCAD's exit)."""
        self._thread = threading.Thread(target=self.run, name="shape-terra", daemon=True)
        self._thread.start()

    def cancel(self):
        """Asks the library to stop."""
        self._cancel.set()

    @property
    def cancelled(self):
        """True once :meth:`cancel` was called."""
        return self._cancel.is_set()

    def done(self):
        """True when the run has finished (or was never started)."""
        return self._thread is None or not self._thread.is_alive()

    def wait(self, timeout=None):
        """Waits for the worker; True when it has finished."""
        if self._thread is not None:
            self._thread.join(timeout)
        return self.done()


def make_params(region=None, library=None, **params):
    """binding.Params from keyword arguments, rejecting names the library does not have (its
    own list, ``st_params_json``) with a clear message."""
    lib = library or load_library()
    known = lib.param_names()
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise TypeError(
            "unknown Shape Terra parameter(s) %s; known: %s" % (", ".join(unknown), ", ".join(known))
        )
    if "units" in known and params.get("units") is None:
        # FreeCAD documents are in mm; say so when the library takes a unit (it reports mm)
        params["units"] = DOCUMENT_UNITS
    return binding.Params(region=region, **params)


# -- results out ------------------------------------------------------------------------


def _vec(v):
    return App.Vector(float(v[0]), float(v[1]), float(v[2]))


def facet_colors(data, report):
    """One colour per triangle: the colour of the feature holding all three of its corners (the
    first such feature), else LEFTOVER_COLOR. Requiring all three keeps the host face's
    triangles that merely touch a feature's rim grey."""
    members = [set(f.get("vertices", [])) for f in report.get("features", [])]
    owner = {}
    for i, vs in enumerate(members):
        for v in vs:
            owner.setdefault(v, i)
    colors = []
    for a, b, c in data.triangles:
        pick = None
        for cand in {owner.get(a), owner.get(b), owner.get(c)}:
            if cand is not None and a in members[cand] and b in members[cand] and c in members[cand]:
                pick = cand if pick is None else min(pick, cand)
        colors.append(feature_color(pick) if pick is not None else LEFTOVER_COLOR)
    return colors


def feature_facets(data, vertices):
    """Indices of the triangles of ``data`` whose three corners are all in ``vertices``: the
    feature's own facets (a host triangle that only touches the rim is not one)."""
    vs = set(vertices)
    return [i for i, (a, b, c) in enumerate(data.triangles) if a in vs and b in vs and c in vs]


def _facet_areas(data):
    areas = getattr(data, "_facet_areas", None)
    if areas is None:
        areas = []
        P = data.points
        for a, b, c in data.triangles:
            (ax, ay, az), (bx, by, bz), (cx, cy, cz) = P[a], P[b], P[c]
            ux, uy, uz = bx - ax, by - ay, bz - az
            vx, vy, vz = cx - ax, cy - ay, cz - az
            nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
            areas.append(0.5 * (nx * nx + ny * ny + nz * nz) ** 0.5)
        data._facet_areas = areas
    return areas


def source_face_indices(data, vertices, facets=None):
    """Zero-based indices of the CAD faces a feature covers, for a tessellated solid.

    The tessellation is made face by face, so every triangle knows its face
    (``data.facet_faces``) and a mesh vertex lies on exactly the faces whose triangles use it.
    A face is the feature's when at least SOURCE_FACE_FRACTION of its area lies in the
    feature's own facets (all three corners feature vertices): a wall or a floor is covered
    whole, the host face only along the rim (its triangles there have a corner off the
    feature). Returns [] for a mesh (no CAD faces).
    """
    if data.facet_faces is None:
        return []
    areas = _facet_areas(data)
    total = {}
    for t, f in enumerate(data.facet_faces):
        total[f] = total.get(f, 0.0) + areas[t]
    inside = {}
    for t in feature_facets(data, vertices) if facets is None else facets:
        f = data.facet_faces[t]
        inside[f] = inside.get(f, 0.0) + areas[t]
    return sorted(f for f, a in inside.items() if total[f] > 0 and a >= SOURCE_FACE_FRACTION * total[f])


def face_name(index):
    """FreeCAD's name of the zero-based face ``index`` ("Face1" for 0)."""
    return "Face%d" % (index + 1)


def arrow_color(index):
    """The colour of feature ``index``'s axis arrow: its colour, darkened to stand out on it."""
    return tuple(0.45 * c for c in feature_color(index))


def arrow_shape(feature, scale):
    """The axis of a feature as a Part shape: a line along ``direction`` over the feature's
    height (from base to tip for a protrusion, floor to opening for a pocket), continued a bit
    past it, with a cone for the head and the profile outline when the report has one.
    ``scale`` (mm) sizes the arrow when the height is tiny."""
    import Part

    d = _vec(feature["direction"])
    if d.Length < 1e-12:
        d = App.Vector(0, 0, 1)
    d.normalize()
    base = _vec(feature.get("base_point", feature.get("centroid", (0, 0, 0))))
    h = float(feature.get("height", 0.0))
    if feature.get("kind") == "pocket":
        start = base - d * h
        end = base
    else:
        start = base
        end = base + d * h
    length = max(h, 0.1 * scale)
    tip = end + d * (0.6 * length)
    parts = []
    if (tip - start).Length > 1e-9:
        parts.append(Part.makeLine(start, tip))
    head = 0.25 * length
    parts.append(Part.makeCone(0.4 * head, 0.0, head, tip, d))
    outline = feature.get("cross_section", {}).get("outline") or []
    if len(outline) >= 3:
        pts = [_vec(p) for p in outline]
        pts.append(pts[0])
        try:
            parts.append(Part.makePolygon(pts))
        except Exception:
            pass
    return Part.makeCompound(parts)


#: Columns of the feature table: header, function of (index, feature).
TABLE_COLUMNS = (
    ("Id", lambda i, f: f.get("id", i)),
    ("Kind", lambda i, f: f.get("kind", "")),
    ("Class", lambda i, f: binding.class_text(f)),
    ("Through", lambda i, f: "yes" if f.get("through") else "no"),
    ("Direction X", lambda i, f: f["direction"][0]),
    ("Direction Y", lambda i, f: f["direction"][1]),
    ("Direction Z", lambda i, f: f["direction"][2]),
    ("Height", lambda i, f: f.get("height", 0.0)),
    ("Profile", lambda i, f: f.get("cross_section", {}).get("shape", "")),
    ("Area", lambda i, f: f.get("cross_section", {}).get("area", 0.0)),
    (
        "Dimensions",
        lambda i, f: ", ".join(
            "%s=%.4g" % kv for kv in sorted(f.get("cross_section", {}).get("dimensions", {}).items())
        ),
    ),
    ("Vertices", lambda i, f: len(f.get("vertices", []))),
    ("Confidence", lambda i, f: f.get("confidence", 0.0)),
    ("Draft", lambda i, f: f["draft_deg"] if f.get("draft_deg") is not None else ""),
    ("Blends", lambda i, f: "; ".join("%s %s %.4g" % (b["edge"], b["kind"], b["size"]) for b in f.get("blends") or [])),
    ("Parent", lambda i, f: f["parent"] if f.get("parent") is not None else ""),
)


def _fmt(v):
    return "%.9g" % v if isinstance(v, float) else str(v)


def dimensions_text(f):
    """A feature's profile measures as text: "radius=8", "length=24, width=14, angle_deg=0"."""
    return ", ".join("%s=%.4g" % kv for kv in sorted(f.get("cross_section", {}).get("dimensions", {}).items()))


def blends_text(f):
    """A feature's blends as text: "base fillet 1.5; top chamfer 1"."""
    return "; ".join("%s %s %.4g" % (b["edge"], b["kind"], b["size"]) for b in f.get("blends") or [])


#: Columns of the task panel's results table: header, value of a feature (numbers sort as
#: numbers), in the order of report-v1.
RESULT_COLUMNS = (
    ("Id", lambda f: int(f.get("id", 0))),
    ("Kind", lambda f: f.get("kind", "")),
    ("Class", binding.class_text),
    ("Through", lambda f: "yes" if f.get("through") else "no"),
    ("Direction", lambda f: "(%.3f, %.3f, %.3f)" % tuple(float(c) + 0.0 for c in f["direction"])),
    ("Height / depth", lambda f: float(f.get("height", 0.0))),
    ("Profile", lambda f: f.get("cross_section", {}).get("shape", "")),
    ("Dimensions", dimensions_text),
    ("Blends", blends_text),
    ("Draft (deg)", lambda f: float(f["draft_deg"]) if f.get("draft_deg") is not None else ""),
    ("Host", lambda f: (f.get("host") or {}).get("shape", "")),
    ("Confidence", lambda f: float(f.get("confidence", 0.0))),
)

#: Columns of the CSV export: header, value of (feature, its object or None).
CSV_COLUMNS = (
    ("id", lambda f, o: f.get("id", "")),
    ("kind", lambda f, o: f.get("kind", "")),
    ("class", lambda f, o: binding.feature_class(f) or ""),
    ("open_ends", lambda f, o: "" if binding.open_ends(f) is None else binding.open_ends(f)),
    ("hole_type", lambda f, o: (binding.hole(f) or {}).get("type", "")),
    ("through", lambda f, o: "true" if f.get("through") else "false"),
    ("direction_x", lambda f, o: f["direction"][0]),
    ("direction_y", lambda f, o: f["direction"][1]),
    ("direction_z", lambda f, o: f["direction"][2]),
    ("height", lambda f, o: f.get("height", "")),
    ("base_x", lambda f, o: f.get("base_point", ("", "", ""))[0]),
    ("base_y", lambda f, o: f.get("base_point", ("", "", ""))[1]),
    ("base_z", lambda f, o: f.get("base_point", ("", "", ""))[2]),
    ("profile", lambda f, o: f.get("cross_section", {}).get("shape", "")),
    ("area", lambda f, o: f.get("cross_section", {}).get("area", "")),
    ("dimensions", lambda f, o: dimensions_text(f)),
    ("blends", lambda f, o: blends_text(f)),
    ("draft_deg", lambda f, o: f["draft_deg"] if f.get("draft_deg") is not None else ""),
    ("host", lambda f, o: (f.get("host") or {}).get("shape", "")),
    ("parent", lambda f, o: f["parent"] if f.get("parent") is not None else ""),
    ("confidence", lambda f, o: f.get("confidence", "")),
    ("vertex_count", lambda f, o: len(f.get("vertices", []))),
    ("source_faces", lambda f, o: " ".join(source_face_names(o)) if o is not None else ""),
)


def report_of(group):
    """The report-v1 document of a result group (the library's own JSON, as stored)."""
    return json.loads(group.ReportJson)


def feature_objects(group):
    """The feature objects of a result group, by report id."""
    return {o.FeatureId: o for o in group.Group if hasattr(o, "FeatureId") and hasattr(o, "Kind")}


def source_face_names(obj):
    """The face names in a feature object's SourceFaces ([] for a mesh's feature)."""
    out = []
    for _, subs in getattr(obj, "SourceFaces", None) or []:
        out.extend(subs if isinstance(subs, (list, tuple)) else [subs])
    return out


def export_json(group, path):
    """Writes the group's report, the library's own report-v1 JSON, to ``path``."""
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(group.ReportJson)
        fh.write("\n")


def export_csv(group, path, ids=None):
    """Writes one CSV row per feature (CSV_COLUMNS) to ``path``; ``ids``: only these features
    (the panel's filter), in this order."""
    import csv

    report = report_of(group)
    objs = feature_objects(group)
    feats = {f["id"]: f for f in report.get("features", [])}
    order = list(ids) if ids is not None else [f["id"] for f in report.get("features", [])]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow([h for h, _ in CSV_COLUMNS])
        for i in order:
            f = feats[i]
            w.writerow([_fmt(get(f, objs.get(i))) for _, get in CSV_COLUMNS])


def _column(n):
    s = ""
    n += 1
    while n:
        n, r = divmod(n - 1, 26)
        s = chr(65 + r) + s
    return s


def _cell_text(v):
    if isinstance(v, float):
        return "%.6g" % v
    text = str(v)
    # a leading quote keeps the spreadsheet from reading text as a formula or number
    return text if isinstance(v, int) else "'" + text


def _add(obj, type_, name, group, doc, value):
    obj.addProperty(type_, name, group, doc)
    setattr(obj, name, value)


def build_results(doc, source, data, report, max_length=None, region=None):
    """Writes the result of one run into ``doc`` inside one transaction and returns the group.

    The group ("Shape Terra features") holds: the analysed mesh coloured per feature
    (``FaceColors``, one colour per triangle), one ``Part::Feature`` per feature whose shape is
    its axis arrow and whose properties carry the report (Kind, Through, Direction, Height,
    BasePoint, Centroid, Profile, Area, Dimensions, Vertices, VertexCount, Confidence, and
    report-v1's optional Host, Draft, Blends, Parent), and a
    spreadsheet listing all features. Any error aborts the transaction, leaving the document
    as it was.
    """
    features = report.get("features", [])
    doc.openTransaction("Shape Terra: recognize features")
    try:
        group = doc.addObject("App::DocumentObjectGroup", "ShapeTerra")
        group.Label = "Shape Terra features of %s" % source.Label
        _add(group, "App::PropertyLink", "Source", "Shape Terra", "The analysed object", source)
        _add(group, "App::PropertyInteger", "FeatureCount", "Shape Terra", "Number of features", len(features))
        _add(group, "App::PropertyString", "Schema", "Shape Terra", "Schema of the report", report.get("schema", ""))
        _add(group, "App::PropertyString", "ReportJson", "Shape Terra", "The whole report-v1 document", json.dumps(report))
        if max_length is not None:
            _add(group, "App::PropertyLength", "MaxLength", "Shape Terra", "Tessellation edge length", float(max_length))
        _add(
            group, "App::PropertyIntegerList", "Region", "Shape Terra",
            "Vertices analysed (empty: all)", list(region or []),
        )

        mesh_obj = doc.addObject("Mesh::Feature", "ShapeTerraMesh")
        mesh_obj.Label = "Analysed mesh of %s" % source.Label
        mesh_obj.Mesh = data.to_mesh()
        _add(
            mesh_obj, "App::PropertyColorList", "FaceColors", "Shape Terra",
            "Colour of each triangle: its feature's, grey for none", facet_colors(data, report),
        )
        group.addObject(mesh_obj)
        _add(group, "App::PropertyLink", "AnalysedMesh", "Shape Terra", "The coloured mesh", mesh_obj)

        bb = mesh_obj.Mesh.BoundBox
        scale = bb.DiagonalLength if bb.isValid() else 1.0
        feature_objs = []
        for i, f in enumerate(features):
            o = doc.addObject("Part::Feature", "Feature%03d" % i)
            cs = f.get("cross_section", {})
            o.Label = "%s %d (%s)" % (f.get("kind", "feature").capitalize(), i, cs.get("shape", "?"))
            o.Shape = arrow_shape(f, scale)
            g = "Feature"
            _add(o, "App::PropertyInteger", "FeatureId", g, "Index in the report", int(f.get("id", i)))
            _add(o, "App::PropertyString", "Kind", g, "protrusion or pocket", f.get("kind", ""))
            _add(o, "App::PropertyBool", "Through", g, "Opens on both ends (direction up to sign)", bool(f.get("through")))
            _add(o, "App::PropertyVector", "Direction", g, "Unit axis: host face's outward normal", _vec(f["direction"]))
            _add(o, "App::PropertyLength", "Height", g, "Height or depth along Direction", float(f.get("height", 0.0)))
            _add(o, "App::PropertyVector", "BasePoint", g, "Where the axis meets the host face", _vec(f.get("base_point", (0, 0, 0))))
            _add(o, "App::PropertyVector", "Centroid", g, "Centroid of the feature's vertices", _vec(f.get("centroid", (0, 0, 0))))
            _add(o, "App::PropertyString", "Profile", g, "Cross-section shape", cs.get("shape", ""))
            _add(o, "App::PropertyArea", "Area", g, "Cross-section area", float(cs.get("area", 0.0)))
            _add(
                o, "App::PropertyMap", "Dimensions", g, "Cross-section measures (mm, deg)",
                {k: "%.9g" % v for k, v in cs.get("dimensions", {}).items()},
            )
            _add(o, "App::PropertyIntegerList", "Vertices", g, "Indices of the analysed mesh's vertices", list(f.get("vertices", [])))
            _add(o, "App::PropertyInteger", "VertexCount", g, "Number of vertices", len(f.get("vertices", [])))
            _add(o, "App::PropertyFloat", "Confidence", g, "How sure the recognizer is, 0 to 1", float(f.get("confidence", 0.0)))
            # report-v1's optional fields, where the report gives them
            host = f.get("host") or {}
            _add(o, "App::PropertyString", "Host", g, "Shape of the host surface (plane, cylinder, ...)", host.get("shape", ""))
            if f.get("draft_deg") is not None:
                _add(o, "App::PropertyAngle", "Draft", g, "Wall taper, positive narrowing toward tip or floor", float(f["draft_deg"]))
            blends = f.get("blends") or []
            _add(
                o, "App::PropertyStringList", "Blends", g, "Edge treatments: edge kind size (mm)",
                ["%s %s %.4g" % (b["edge"], b["kind"], b["size"]) for b in blends],
            )
            _add(
                o, "App::PropertyInteger", "Parent", g, "Id of the feature this one lies in or on (-1: none)",
                int(f["parent"]) if f.get("parent") is not None else -1,
            )
            # report-v1's machining fields: "" or -1 where the report gives none, as Host and Parent
            _add(
                o, "App::PropertyString", "Class", g, "What a machinist calls it (hole, slot, boss, ...; empty: not given)",
                binding.feature_class(f) or "",
            )
            ends = binding.open_ends(f)
            _add(
                o, "App::PropertyInteger", "OpenEnds", g, "Slots and steps: ends open through the stock (-1: not given)",
                -1 if ends is None else ends,
            )
            h = binding.hole(f)
            _add(o, "App::PropertyString", "HoleType", g, "simple, counterbore, countersink, counterdrill (empty: no hole)", (h or {}).get("type", ""))
            if h is not None:
                _add(o, "App::PropertyLength", "HoleDiameter", g, "The hole's own diameter", float(h["diameter"]))
                _add(o, "App::PropertyLength", "HoleDepth", g, "Its depth from its host", float(h["depth"]))
                _add(o, "App::PropertyString", "HoleBottom", g, "flat, cone (drill point) or through", h.get("bottom", ""))
                _add(o, "App::PropertyString", "HoleStandard", g, "The standard size it matches (empty: none)", h.get("standard") or "")
            facets = feature_facets(data, f.get("vertices", []))
            _add(o, "App::PropertyIntegerList", "Facets", g, "The analysed mesh's facets of the feature (all corners on it)", facets)
            if data.facet_faces is not None:
                names = [face_name(k) for k in source_face_indices(data, f.get("vertices", []), facets)]
                o.addProperty(
                    "App::PropertyLinkSubList", "SourceFaces", g,
                    "The analysed solid's faces that the feature covers",
                )
                o.SourceFaces = [(source, names)] if names else []
            group.addObject(o)
            feature_objs.append(o)

        sheet = doc.addObject("Spreadsheet::Sheet", "ShapeTerraTable")
        sheet.Label = "Shape Terra feature table"
        for c, (head, _) in enumerate(TABLE_COLUMNS):
            sheet.set("%s1" % _column(c), _cell_text(head))
        for r, f in enumerate(features):
            for c, (_, get) in enumerate(TABLE_COLUMNS):
                sheet.set("%s%d" % (_column(c), r + 2), _cell_text(get(r, f)))
        group.addObject(sheet)
        _add(group, "App::PropertyLink", "Table", "Shape Terra", "The feature table", sheet)
        # recompute only what was added: the user's other objects are none of our business
        doc.recompute([group, mesh_obj, sheet] + feature_objs)
        doc.commitTransaction()
    except Exception:
        doc.abortTransaction()
        raise
    if App.GuiUp:
        style_results(group)
    return group


def select_feature(group, feature_obj):
    """GUI: selects a feature as the results table does: its object (the tree follows), the
    solid's faces in SourceFaces, and the feature's facets on the analysed mesh (the coloured
    mesh is what the 3D view shows; the solid is hidden under it)."""
    import FreeCADGui as Gui

    Gui.Selection.clearSelection()
    mesh = getattr(group, "AnalysedMesh", None)
    if mesh is not None and mesh.ViewObject is not None:
        mesh.ViewObject.clearSelection()
    if feature_obj is None:
        return
    Gui.Selection.addSelection(feature_obj)
    for src, subs in getattr(feature_obj, "SourceFaces", None) or []:
        subs = list(subs) if isinstance(subs, (list, tuple)) else [subs]
        if subs:
            Gui.Selection.addSelection(src, subs)
    if mesh is not None and mesh.ViewObject is not None and len(feature_obj.Facets):
        mesh.ViewObject.addSelection(list(feature_obj.Facets))


def style_results(group):
    """View settings of a result group (GUI only): per-triangle colours on the mesh, feature
    colours on the arrows, the source hidden so the coloured mesh shows."""
    try:
        mesh_obj = group.AnalysedMesh
        vo = mesh_obj.ViewObject
        vo.Coloring = True
        for o in group.Group:
            if o.isDerivedFrom("Part::Feature") and hasattr(o, "FeatureId"):
                col = arrow_color(o.FeatureId)
                o.ViewObject.LineColor = col
                o.ViewObject.PointColor = col
                o.ViewObject.ShapeColor = col
                o.ViewObject.LineWidth = 3.0
        src = group.Source
        if src is not None and src.ViewObject is not None:
            src.ViewObject.Visibility = False
    except Exception as e:
        App.Console.PrintWarning("Shape Terra: could not style the results: %s\n" % e)


# -- the scripting entry ----------------------------------------------------------------


def recognize(obj, faces=None, max_length=DEFAULT_MAX_LENGTH, progress=None, cancel=None, library=None, **params):
    """Recognizes the features of ``obj`` (a Mesh feature or a Part/PartDesign solid) and
    returns the result group, as the command does.

    ``faces``: sub-element names restricting the analysis ("Face3" for solids, "Facet12" for
    meshes); ``max_length``: tessellation edge length of solids in mm (default 2);
    ``progress(stage, fraction)`` and ``cancel`` (a threading.Event) as in binding; the other
    keywords are the library parameters, by the names of the report's ``params``
    (``binding.defaults()`` lists every one: eigenpairs, eigen_tol, similarity, t_min, t_max,
    t_step, mu, edge_length, refine, seed, method, skip_heat, ...). Raises binding.ShapeTerraError (or InputError) with a clear
    message on failure, leaving the document unchanged.
    """
    if obj is None or getattr(obj, "Document", None) is None:
        raise InputError("recognize needs a document object (got %r)" % (obj,))
    data = mesh_data_of(obj, max_length, progress, cancel)
    region = region_of(data, faces)
    # FreeCAD's lengths are millimetres whatever the part's size: no guess from the size.
    params.setdefault("units", "mm")
    p = make_params(region=region, library=library, **params)
    job = Job(data, p, library, progress, cancel)
    job.run()
    if job.error is not None:
        raise job.error
    return build_results(
        obj.Document, obj, data, job.report, max_length if data.facet_faces is not None else None, region
    )
