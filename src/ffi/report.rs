//! `st_report`: the report as report-v1 JSON and through typed accessors, so a host needs no
//! JSON parser.

use super::{Failure, ffi_guard, st_status};
use crate::report::{
    BaseKind, Feature, FeatureClass, FeatureKind, HoleBottom, HoleType, Report, TrianglesByRole,
};
use std::ffi::{CString, c_char};

/// A recognition's report. Opaque to C; everything it hands out (JSON text, arrays, strings)
/// is owned by it and valid until [`st_report_free`].
///
/// Thread safety: immutable; may be read by several threads at once.
pub struct st_report {
    pub(crate) report: Report,
    json: CString,
    labels: Vec<i32>,
    kind_names: Vec<CString>,
    shape_names: Vec<CString>,
    /// Host shape names ("" for a feature without a host), one per feature.
    host_names: Vec<CString>,
    warnings: Vec<CString>,
    /// Class names (report-v1 `class`), one per feature, `None` where the report gives none.
    class_names: Vec<Option<CString>>,
    /// Hole type names (report-v1 `hole.type`), one per feature, `None` for a feature without
    /// `hole`.
    hole_type_names: Vec<Option<CString>>,
    /// Hole standard sizes in words (report-v1 `hole.standard`), one per feature.
    hole_standards: Vec<Option<CString>>,
    /// The base's kind name and cross-section shape, when the report has a base.
    base_kind_name: Option<CString>,
    base_shape: Option<CString>,
    /// Pattern kind names ("linear", "polar"), one per pattern.
    pattern_kinds: Vec<CString>,
}

/// Which edge of a feature a blend treats (report-v1 `blends[].edge`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_blend_edge {
    /// Where a protrusion meets its host.
    ST_BLEND_BASE = 0,
    /// A protrusion's tip edge.
    ST_BLEND_TOP = 1,
    /// Where a pocket meets its host.
    ST_BLEND_RIM = 2,
    /// A pocket's floor edge.
    ST_BLEND_FLOOR = 3,
}

/// Fillet or chamfer (report-v1 `blends[].kind`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_blend_kind {
    /// A rounded edge; its size is the radius.
    ST_BLEND_FILLET = 0,
    /// A bevelled edge; its size is the leg.
    ST_BLEND_CHAMFER = 1,
}

/// Kind of a feature. Later versions may report kinds this header does not know: they come
/// as `ST_FEATURE_OTHER`, with their name from [`st_report_feature_kind_name`]. Kinds are added
/// at the end, so that a value keeps its number across versions.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_feature_kind {
    /// Material added on a host face: boss, pad, rib.
    ST_FEATURE_PROTRUSION = 0,
    /// Material removed: pocket, blind or through hole, slot.
    ST_FEATURE_POCKET = 1,
    /// A kind added after this header.
    ST_FEATURE_OTHER = 2,
    /// A bevelled edge of the part that is no feature's own blend (measures from
    /// [`st_report_feature_edge_blend`]).
    ST_FEATURE_CHAMFER = 3,
    /// A rounded edge of the part that is no feature's own blend.
    ST_FEATURE_FILLET = 4,
}

/// What a machinist or a CAM system calls a feature (report-v1 `class`), in the order of
/// report-v1's list. Later versions may add classes at the end (their name then comes from
/// [`st_report_feature_class_name`]), so a value keeps its number across versions.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_feature_class {
    /// A round pocket: straight or tapered walls, blind or through.
    ST_CLASS_HOLE = 0,
    /// A closed through pocket that is not round.
    ST_CLASS_PASSAGE = 1,
    /// A closed blind pocket that is not round.
    ST_CLASS_POCKET = 2,
    /// A channel open through the stock at one or both ends (see
    /// [`st_report_feature_open_ends`]).
    ST_CLASS_SLOT = 3,
    /// Material taken away along an edge of the stock.
    ST_CLASS_STEP = 4,
    /// A cut around a turned surface's axis.
    ST_CLASS_GROOVE = 5,
    /// A round protrusion.
    ST_CLASS_BOSS = 6,
    /// A protrusion that is not round.
    ST_CLASS_PAD = 7,
    /// A thin wall.
    ST_CLASS_RIB = 8,
    /// A shallow smooth depression without walls.
    ST_CLASS_DIMPLE = 9,
    /// A raised smooth cap without walls.
    ST_CLASS_BUMP = 10,
    /// A bevelled edge of the part.
    ST_CLASS_CHAMFER = 11,
    /// A rounded edge of the part.
    ST_CLASS_FILLET = 12,
    /// Anything else (also what an absent class is written as, with `*known` false).
    ST_CLASS_OTHER = 13,
}

/// A hole's type (report-v1 `hole.type`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_hole_type {
    /// One diameter.
    ST_HOLE_SIMPLE = 0,
    /// Under a wider flat-bottomed hole (the counterbore, its parent).
    ST_HOLE_COUNTERBORE = 1,
    /// With a conical rim chamfer.
    ST_HOLE_COUNTERSINK = 2,
    /// Under a wider hole whose floor is a cone down to it.
    ST_HOLE_COUNTERDRILL = 3,
}

/// How a hole ends (report-v1 `hole.bottom`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_hole_bottom {
    /// A flat floor.
    ST_BOTTOM_FLAT = 0,
    /// A drill point (its angle from [`st_report_feature_hole_tip_angle`]).
    ST_BOTTOM_CONE = 1,
    /// Open on both ends.
    ST_BOTTOM_THROUGH = 2,
}

/// The role of a feature's triangles (report-v1 `triangles`), passed as an int to
/// [`st_report_feature_triangles`] so that a value outside the enum is refused rather than
/// undefined.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_triangle_role {
    /// The walls between host and floor or tip.
    ST_ROLE_WALL = 0,
    /// A pocket's floor.
    ST_ROLE_FLOOR = 1,
    /// A protrusion's tip.
    ST_ROLE_CAP = 2,
    /// The feature's own fillets and chamfers (an edge treatment's band).
    ST_ROLE_BLEND = 3,
}

/// How the stock is made (report-v1 `base.kind`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_base_kind {
    /// A profile swept along the base's direction (a block, a plate).
    ST_BASE_EXTRUSION = 0,
    /// A profile turned about the base's direction (a shaft, a flange).
    ST_BASE_REVOLUTION = 1,
    /// Neither (also what an absent base is written as, with `*known` false).
    ST_BASE_OTHER = 2,
}

/// The role of the stock's triangles (report-v1 `base.triangles`), passed as an int to
/// [`st_report_base_triangles`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_base_role {
    /// On the stock's sides (parallel to, or around, its direction).
    ST_BASE_SIDE = 0,
    /// On its two ends (normal to its direction).
    ST_BASE_END = 1,
}

fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// The report's string of a value whose serde attributes name it (`HoleType`, `HoleBottom`,
/// `BaseKind` have no `as_str`): the string comes from the one place that writes the JSON, so
/// the two cannot differ.
fn report_name<T: serde::Serialize>(value: &T) -> CString {
    let v = serde_json::to_value(value).expect("a report enum serializes");
    c_text(v.as_str().unwrap_or_default())
}

/// A string the report may lack, as C reads it: NULL when absent.
fn opt_ptr(s: &Option<CString>) -> *const c_char {
    s.as_ref().map_or(std::ptr::null(), |c| c.as_ptr())
}

impl st_report {
    pub(crate) fn new(report: Report) -> Result<Self, Failure> {
        let n = report.input.vertices;
        // Reserved fallibly: a report read back from JSON (`st_report_from_json`) may claim a
        // vertex count no memory holds, which must be a failure, not an abort.
        let mut labels = Vec::new();
        labels.try_reserve_exact(n).map_err(|_| {
            Failure::invalid(format!(
                "the report's input.vertices ({n}) is too many to label"
            ))
        })?;
        labels.resize(n, -1i32);
        for f in &report.features {
            let id = i32::try_from(f.id).map_err(|_| {
                Failure::new(st_status::ST_ERR_INTERNAL, "feature id exceeds int32")
            })?;
            for &v in &f.vertices {
                // A vertex on two features keeps the first (lowest id).
                if let Some(l) = labels.get_mut(v as usize) {
                    if *l < 0 {
                        *l = id;
                    }
                }
            }
        }
        let json = CString::new(report.to_json()).map_err(|_| {
            // serde_json escapes every control character, so this cannot happen.
            Failure::new(st_status::ST_ERR_INTERNAL, "report JSON holds a NUL byte")
        })?;
        Ok(Self {
            kind_names: report
                .features
                .iter()
                .map(|f| c_text(f.kind.as_str()))
                .collect(),
            shape_names: report
                .features
                .iter()
                .map(|f| c_text(&f.cross_section.shape))
                .collect(),
            host_names: report
                .features
                .iter()
                .map(|f| c_text(f.host.as_ref().map_or("", |h| h.shape.as_str())))
                .collect(),
            warnings: report.warnings.iter().map(|w| c_text(w)).collect(),
            class_names: report
                .features
                .iter()
                .map(|f| f.class.map(|c| c_text(c.as_str())))
                .collect(),
            hole_type_names: report
                .features
                .iter()
                .map(|f| f.hole.as_ref().map(|h| report_name(&h.hole_type)))
                .collect(),
            hole_standards: report
                .features
                .iter()
                .map(|f| {
                    f.hole
                        .as_ref()
                        .and_then(|h| h.standard.as_deref())
                        .map(c_text)
                })
                .collect(),
            base_kind_name: report.base.as_ref().map(|b| report_name(&b.kind)),
            base_shape: report.base.as_ref().map(|b| c_text(&b.cross_section.shape)),
            pattern_kinds: report.patterns.iter().map(|p| c_text(&p.kind)).collect(),
            report,
            json,
            labels,
        })
    }

    fn feature(&self, name: &str, i: usize) -> Result<&Feature, Failure> {
        self.report.features.get(i).ok_or_else(|| {
            Failure::invalid(format!(
                "{name}: feature {i} does not exist (the report has {} features)",
                self.report.features.len()
            ))
        })
    }
}

/// The report as report-v1 JSON (UTF-8, NUL-terminated), owned by the report; NULL for a NULL
/// report.
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_json(report: *const st_report) -> *const c_char {
    ffi_guard!("st_report_json", [report], {
        Ok(unsafe { &*report }.json.as_ptr())
    })
}

/// A report read back from its report-v1 JSON (what [`st_report_json`] gave, a saved
/// `shape-terra recognize --json` file, the FreeCAD add-on's stored report), so that a host reads
/// a stored report through the same accessors as a fresh one. Writes it to `*out` (NULL on
/// failure; free it with [`st_report_free`]). `ST_ERR_PARSE` when `json` is not a report-v1
/// document (the message names the line and column), `ST_ERR_INVALID_ARGUMENT` when it is not
/// UTF-8.
///
/// # Safety
/// `json` is NULL or a NUL-terminated string; `out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_from_json(
    json: *const c_char,
    out: *mut *mut st_report,
) -> st_status {
    ffi_guard!("st_report_from_json", [json, out], clear[out], {
        let text = unsafe { std::ffi::CStr::from_ptr(json) }
            .to_str()
            .map_err(|_| Failure::invalid("st_report_from_json: `json` is not valid UTF-8"))?;
        let report: Report = serde_json::from_str(text).map_err(|e| {
            Failure::new(
                st_status::ST_ERR_PARSE,
                format!("st_report_from_json: not a report-v1 document: {e}"),
            )
        })?;
        let r = st_report::new(report)?;
        unsafe { *out = Box::into_raw(Box::new(r)) };
        Ok(st_status::ST_OK)
    })
}

/// Frees a report and everything it handed out; NULL is allowed and does nothing.
///
/// # Safety
/// `report` is NULL or a pointer from `st_recognize` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_free(report: *mut st_report) {
    ffi_guard!("st_report_free", [], {
        if !report.is_null() {
            drop(unsafe { Box::from_raw(report) });
        }
        Ok(())
    })
}

/// Number of recognized features (0 for a NULL report, with a last error).
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_count(report: *const st_report) -> usize {
    ffi_guard!("st_report_feature_count", [report], {
        Ok(unsafe { &*report }.report.features.len())
    })
}

/// Number of vertices of the analysed input mesh: the length of [`st_report_labels`].
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_input_vertex_count(report: *const st_report) -> usize {
    ffi_guard!("st_report_input_vertex_count", [report], {
        Ok(unsafe { &*report }.labels.len())
    })
}

/// One int32 per input vertex: the id of the feature it lies on (the lowest, should two
/// features share it), or -1 for a leftover vertex. Writes the array (owned by the report) to
/// `*labels` and its length to `*n`.
///
/// # Safety
/// `report` is NULL or a live report; `labels` and `n` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_labels(
    report: *const st_report,
    labels: *mut *const i32,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_labels", [report, labels, n], {
        let r = unsafe { &*report };
        unsafe {
            *labels = r.labels.as_ptr();
            *n = r.labels.len();
        }
        Ok(st_status::ST_OK)
    })
}

/// Kind of feature `i` (0-based, below [`st_report_feature_count`]).
///
/// # Safety
/// `report` is NULL or a live report; `kind` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_kind(
    report: *const st_report,
    i: usize,
    kind: *mut st_feature_kind,
) -> st_status {
    ffi_guard!("st_report_feature_kind", [report, kind], {
        let f = unsafe { &*report }.feature("st_report_feature_kind", i)?;
        let k = match f.kind {
            FeatureKind::Protrusion => st_feature_kind::ST_FEATURE_PROTRUSION,
            FeatureKind::Pocket => st_feature_kind::ST_FEATURE_POCKET,
            FeatureKind::Chamfer => st_feature_kind::ST_FEATURE_CHAMFER,
            FeatureKind::Fillet => st_feature_kind::ST_FEATURE_FILLET,
        };
        unsafe { *kind = k };
        Ok(st_status::ST_OK)
    })
}

/// The report's name of feature `i`'s kind ("protrusion", "pocket", ...), owned by the report;
/// NULL when `i` is out of range.
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_kind_name(
    report: *const st_report,
    i: usize,
) -> *const c_char {
    ffi_guard!("st_report_feature_kind_name", [report], {
        let r = unsafe { &*report };
        r.feature("st_report_feature_kind_name", i)?;
        Ok(r.kind_names[i].as_ptr())
    })
}

/// Whether feature `i` opens on both ends (a through hole; its direction is then defined up to
/// sign only).
///
/// # Safety
/// `report` is NULL or a live report; `through` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_through(
    report: *const st_report,
    i: usize,
    through: *mut bool,
) -> st_status {
    ffi_guard!("st_report_feature_through", [report, through], {
        let f = unsafe { &*report }.feature("st_report_feature_through", i)?;
        unsafe { *through = f.through };
        Ok(st_status::ST_OK)
    })
}

/// Unit direction of feature `i` (the host face's outward normal: base to tip, floor to
/// opening), written to `direction[0..3]`.
///
/// # Safety
/// `report` is NULL or a live report; `direction` is NULL or valid for writing 3 doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_direction(
    report: *const st_report,
    i: usize,
    direction: *mut f64,
) -> st_status {
    ffi_guard!("st_report_feature_direction", [report, direction], {
        let f = unsafe { &*report }.feature("st_report_feature_direction", i)?;
        unsafe { std::ptr::copy_nonoverlapping(f.direction.as_ptr(), direction, 3) };
        Ok(st_status::ST_OK)
    })
}

/// Height (protrusion) or depth (pocket) of feature `i` along its direction, in mesh units.
///
/// # Safety
/// `report` is NULL or a live report; `height` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_height(
    report: *const st_report,
    i: usize,
    height: *mut f64,
) -> st_status {
    ffi_guard!("st_report_feature_height", [report, height], {
        let f = unsafe { &*report }.feature("st_report_feature_height", i)?;
        unsafe { *height = f.height };
        Ok(st_status::ST_OK)
    })
}

/// Centroid of feature `i`'s vertices, in mesh coordinates, written to `centroid[0..3]`.
///
/// # Safety
/// `report` is NULL or a live report; `centroid` is NULL or valid for writing 3 doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_centroid(
    report: *const st_report,
    i: usize,
    centroid: *mut f64,
) -> st_status {
    ffi_guard!("st_report_feature_centroid", [report, centroid], {
        let f = unsafe { &*report }.feature("st_report_feature_centroid", i)?;
        unsafe { std::ptr::copy_nonoverlapping(f.centroid.as_ptr(), centroid, 3) };
        Ok(st_status::ST_OK)
    })
}

/// Where feature `i`'s axis meets its host face, written to `point[0..3]`.
///
/// # Safety
/// `report` is NULL or a live report; `point` is NULL or valid for writing 3 doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_base_point(
    report: *const st_report,
    i: usize,
    point: *mut f64,
) -> st_status {
    ffi_guard!("st_report_feature_base_point", [report, point], {
        let f = unsafe { &*report }.feature("st_report_feature_base_point", i)?;
        unsafe { std::ptr::copy_nonoverlapping(f.base_point.as_ptr(), point, 3) };
        Ok(st_status::ST_OK)
    })
}

/// The recognizer's confidence in feature `i`, in [0, 1].
///
/// # Safety
/// `report` is NULL or a live report; `confidence` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_confidence(
    report: *const st_report,
    i: usize,
    confidence: *mut f64,
) -> st_status {
    ffi_guard!("st_report_feature_confidence", [report, confidence], {
        let f = unsafe { &*report }.feature("st_report_feature_confidence", i)?;
        unsafe { *confidence = f.confidence };
        Ok(st_status::ST_OK)
    })
}

/// Shape of feature `i`'s cross-section ("circle", "rectangle", "hexagon", "slot", "polygon",
/// "L" or "other"), owned by the report; NULL when `i` is out of range.
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_shape(
    report: *const st_report,
    i: usize,
) -> *const c_char {
    ffi_guard!("st_report_feature_shape", [report], {
        let r = unsafe { &*report };
        r.feature("st_report_feature_shape", i)?;
        Ok(r.shape_names[i].as_ptr())
    })
}

/// Area of feature `i`'s cross-section, in squared mesh units.
///
/// # Safety
/// `report` is NULL or a live report; `area` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_area(
    report: *const st_report,
    i: usize,
    area: *mut f64,
) -> st_status {
    ffi_guard!("st_report_feature_area", [report, area], {
        let f = unsafe { &*report }.feature("st_report_feature_area", i)?;
        unsafe { *area = f.cross_section.area };
        Ok(st_status::ST_OK)
    })
}

/// Number of input vertices on feature `i`'s surface.
///
/// # Safety
/// `report` is NULL or a live report; `n` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_vertex_count(
    report: *const st_report,
    i: usize,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_feature_vertex_count", [report, n], {
        let f = unsafe { &*report }.feature("st_report_feature_vertex_count", i)?;
        unsafe { *n = f.vertices.len() };
        Ok(st_status::ST_OK)
    })
}

/// The input vertices on feature `i`'s surface, ascending: writes the array (owned by the
/// report) to `*vertices` and its length to `*n`.
///
/// # Safety
/// `report` is NULL or a live report; `vertices` and `n` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_vertices(
    report: *const st_report,
    i: usize,
    vertices: *mut *const u32,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_feature_vertices", [report, vertices, n], {
        let f = unsafe { &*report }.feature("st_report_feature_vertices", i)?;
        unsafe {
            *vertices = f.vertices.as_ptr();
            *n = f.vertices.len();
        }
        Ok(st_status::ST_OK)
    })
}

/// Number of warnings of the report (what the tool assumed or repaired: a refined copy used for
/// the heat stages, eigenpairs that did not converge, ...).
///
/// # Safety
/// `report` is NULL or a live report; `n` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_warning_count(
    report: *const st_report,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_warning_count", [report, n], {
        unsafe { *n = (*report).warnings.len() };
        Ok(st_status::ST_OK)
    })
}

/// Warning `k` (below [`st_report_warning_count`]) as text owned by the report; NULL when `k`
/// is out of range.
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_warning(report: *const st_report, k: usize) -> *const c_char {
    ffi_guard!("st_report_warning", [report], {
        let r = unsafe { &*report };
        r.warnings.get(k).map(|w| w.as_ptr()).ok_or_else(|| {
            Failure::invalid(format!(
                "st_report_warning: warning {k} does not exist (the report has {})",
                r.warnings.len()
            ))
        })
    })
}

/// Shape of feature `i`'s host ("plane", "cylinder", "cone", "sphere", "torus", "other"), or
/// "" when the method reports no host (the paper's); owned by the report, NULL when `i` is out
/// of range.
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_host_shape(
    report: *const st_report,
    i: usize,
) -> *const c_char {
    ffi_guard!("st_report_feature_host_shape", [report], {
        let r = unsafe { &*report };
        r.feature("st_report_feature_host_shape", i)?;
        Ok(r.host_names[i].as_ptr())
    })
}

/// The axis (unit) of feature `i`'s host, when its shape has one (a cylinder; a cone, from
/// its apex into it): written to `axis[0..3]` with `*known` true; otherwise `*known` false
/// and `axis` zeroed.
///
/// # Safety
/// `report` is NULL or a live report; `axis` is NULL or writable for 3 doubles; `known` is
/// NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_host_axis(
    report: *const st_report,
    i: usize,
    axis: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!("st_report_feature_host_axis", [report, axis, known], {
        let f = unsafe { &*report }.feature("st_report_feature_host_axis", i)?;
        let a = f.host.as_ref().and_then(|h| h.axis);
        unsafe {
            std::ptr::copy_nonoverlapping(a.unwrap_or([0.0; 3]).as_ptr(), axis, 3);
            *known = a.is_some();
        }
        Ok(st_status::ST_OK)
    })
}

/// The radius of feature `i`'s host (a cylinder or sphere; a cone's at the feature's base
/// point), in mesh units, with `*known` true; `*known` false and `*radius` 0 for a plane or
/// when the report gives no host.
///
/// # Safety
/// `report` is NULL or a live report; `radius` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_host_radius(
    report: *const st_report,
    i: usize,
    radius: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!("st_report_feature_host_radius", [report, radius, known], {
        let f = unsafe { &*report }.feature("st_report_feature_host_radius", i)?;
        let r = f.host.as_ref().and_then(|h| h.radius);
        unsafe {
            *radius = r.unwrap_or(0.0);
            *known = r.is_some();
        }
        Ok(st_status::ST_OK)
    })
}

/// The apex of feature `i`'s host when it is a cone: written to `apex[0..3]` with `*known`
/// true; otherwise `*known` false and `apex` zeroed.
///
/// # Safety
/// `report` is NULL or a live report; `apex` is NULL or writable for 3 doubles; `known` is
/// NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_host_apex(
    report: *const st_report,
    i: usize,
    apex: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!("st_report_feature_host_apex", [report, apex, known], {
        let f = unsafe { &*report }.feature("st_report_feature_host_apex", i)?;
        let a = f.host.as_ref().and_then(|h| h.apex);
        unsafe {
            std::ptr::copy_nonoverlapping(a.unwrap_or([0.0; 3]).as_ptr(), apex, 3);
            *known = a.is_some();
        }
        Ok(st_status::ST_OK)
    })
}

/// The half-angle of feature `i`'s host when it is a cone (between its axis and its surface),
/// in degrees, with `*known` true; otherwise `*known` false and `*degrees` 0.
///
/// # Safety
/// `report` is NULL or a live report; `degrees` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_host_half_angle(
    report: *const st_report,
    i: usize,
    degrees: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!(
        "st_report_feature_host_half_angle",
        [report, degrees, known],
        {
            let f = unsafe { &*report }.feature("st_report_feature_host_half_angle", i)?;
            let d = f.host.as_ref().and_then(|h| h.half_angle_deg);
            unsafe {
                *degrees = d.unwrap_or(0.0);
                *known = d.is_some();
            }
            Ok(st_status::ST_OK)
        }
    )
}

/// The id of the feature that feature `i` lies in or on (a counterbore for the hole in its
/// floor), or -1 when it has none.
///
/// # Safety
/// `report` is NULL or a live report; `parent` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_parent(
    report: *const st_report,
    i: usize,
    parent: *mut i64,
) -> st_status {
    ffi_guard!("st_report_feature_parent", [report, parent], {
        let f = unsafe { &*report }.feature("st_report_feature_parent", i)?;
        unsafe { *parent = f.parent.map_or(-1, |p| p as i64) };
        Ok(st_status::ST_OK)
    })
}

/// Wall taper of feature `i` in degrees (positive when it narrows toward its tip or floor).
/// `*known` is set false, and `*draft_deg` to 0, when the report gives none.
///
/// # Safety
/// `report` is NULL or a live report; `draft_deg` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_draft(
    report: *const st_report,
    i: usize,
    draft_deg: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!("st_report_feature_draft", [report, draft_deg, known], {
        let f = unsafe { &*report }.feature("st_report_feature_draft", i)?;
        unsafe {
            *draft_deg = f.draft_deg.unwrap_or(0.0);
            *known = f.draft_deg.is_some();
        }
        Ok(st_status::ST_OK)
    })
}

/// Number of blends (fillets, chamfers) reported on feature `i` (0 also when none were looked
/// for).
///
/// # Safety
/// `report` is NULL or a live report; `n` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_blend_count(
    report: *const st_report,
    i: usize,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_feature_blend_count", [report, n], {
        let f = unsafe { &*report }.feature("st_report_feature_blend_count", i)?;
        unsafe { *n = f.blends.as_ref().map_or(0, Vec::len) };
        Ok(st_status::ST_OK)
    })
}

/// Blend `k` of feature `i`: its edge, kind and size (fillet radius or chamfer leg, in mesh
/// units).
///
/// # Safety
/// `report` is NULL or a live report; `edge`, `kind` and `size` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_blend(
    report: *const st_report,
    i: usize,
    k: usize,
    edge: *mut st_blend_edge,
    kind: *mut st_blend_kind,
    size: *mut f64,
) -> st_status {
    ffi_guard!("st_report_feature_blend", [report, edge, kind, size], {
        use crate::report::{BlendEdge, BlendKind};
        let f = unsafe { &*report }.feature("st_report_feature_blend", i)?;
        let blends = f.blends.as_deref().unwrap_or(&[]);
        let b = blends.get(k).ok_or_else(|| {
            Failure::invalid(format!(
                "st_report_feature_blend: feature {i} has {} blends, not {}",
                blends.len(),
                k + 1
            ))
        })?;
        unsafe {
            *edge = match b.edge {
                BlendEdge::Base => st_blend_edge::ST_BLEND_BASE,
                BlendEdge::Top => st_blend_edge::ST_BLEND_TOP,
                BlendEdge::Rim => st_blend_edge::ST_BLEND_RIM,
                BlendEdge::Floor => st_blend_edge::ST_BLEND_FLOOR,
            };
            *kind = match b.kind {
                BlendKind::Fillet => st_blend_kind::ST_BLEND_FILLET,
                BlendKind::Chamfer => st_blend_kind::ST_BLEND_CHAMFER,
            };
            *size = b.size;
        }
        Ok(st_status::ST_OK)
    })
}

// ---- Machining class, surfaces and base (report-v1, optional) ----
//
// Each of these fields is optional in report-v1: an accessor of a number or an enum says
// whether the report gives it through `*known` (the value then 0, or the enum's "other"), one
// of a string answers NULL, one of a list answers a NULL array of length 0. A missing value
// is not a failure: the status stays `ST_OK`.

impl st_report {
    fn triangles_of<'a>(
        &'a self,
        name: &str,
        i: usize,
        role: i32,
    ) -> Result<Option<&'a [u32]>, Failure> {
        // The role first: a role outside the enum is wrong whichever feature it names.
        let pick: fn(&TrianglesByRole) -> &[u32] = match role {
            0 => |t| &t.wall,
            1 => |t| &t.floor,
            2 => |t| &t.cap,
            3 => |t| &t.blend,
            other => {
                return Err(Failure::invalid(format!(
                    "{name}: {other} is not an st_triangle_role value (0 to 3)"
                )));
            }
        };
        let f = self.feature(name, i)?;
        Ok(f.triangles.as_ref().map(pick))
    }

    fn base_triangles_of(&self, name: &str, role: i32) -> Result<Option<&[u32]>, Failure> {
        let base = self.report.base.as_ref();
        match role {
            0 => Ok(base.map(|b| &b.triangles.side[..])),
            1 => Ok(base.map(|b| &b.triangles.end[..])),
            other => Err(Failure::invalid(format!(
                "{name}: {other} is not an st_base_role value (0 or 1)"
            ))),
        }
    }

    fn pattern(&self, name: &str, k: usize) -> Result<&crate::report::Pattern, Failure> {
        self.report.patterns.get(k).ok_or_else(|| {
            Failure::invalid(format!(
                "{name}: pattern {k} does not exist (the report has {} patterns)",
                self.report.patterns.len()
            ))
        })
    }
}

/// Feature `i`'s machining class (report-v1 `class`): `*known` true with the class, or false
/// (and `ST_CLASS_OTHER`) when the report gives none.
///
/// # Safety
/// `report` is NULL or a live report; `feature_class` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_class(
    report: *const st_report,
    i: usize,
    feature_class: *mut st_feature_class,
    known: *mut bool,
) -> st_status {
    ffi_guard!("st_report_feature_class", [report, feature_class, known], {
        use st_feature_class as C;
        let f = unsafe { &*report }.feature("st_report_feature_class", i)?;
        let c = match f.class {
            None | Some(FeatureClass::Other) => C::ST_CLASS_OTHER,
            Some(FeatureClass::Hole) => C::ST_CLASS_HOLE,
            Some(FeatureClass::Passage) => C::ST_CLASS_PASSAGE,
            Some(FeatureClass::Pocket) => C::ST_CLASS_POCKET,
            Some(FeatureClass::Slot) => C::ST_CLASS_SLOT,
            Some(FeatureClass::Step) => C::ST_CLASS_STEP,
            Some(FeatureClass::Groove) => C::ST_CLASS_GROOVE,
            Some(FeatureClass::Boss) => C::ST_CLASS_BOSS,
            Some(FeatureClass::Pad) => C::ST_CLASS_PAD,
            Some(FeatureClass::Rib) => C::ST_CLASS_RIB,
            Some(FeatureClass::Dimple) => C::ST_CLASS_DIMPLE,
            Some(FeatureClass::Bump) => C::ST_CLASS_BUMP,
            Some(FeatureClass::Chamfer) => C::ST_CLASS_CHAMFER,
            Some(FeatureClass::Fillet) => C::ST_CLASS_FILLET,
        };
        unsafe {
            *feature_class = c;
            *known = f.class.is_some();
        }
        Ok(st_status::ST_OK)
    })
}

/// The report's name of feature `i`'s class ("hole", "slot", "boss", ...), owned by the
/// report; NULL when the report gives no class, or when `i` is out of range (then with a last
/// error).
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_class_name(
    report: *const st_report,
    i: usize,
) -> *const c_char {
    ffi_guard!("st_report_feature_class_name", [report], {
        let r = unsafe { &*report };
        r.feature("st_report_feature_class_name", i)?;
        Ok(opt_ptr(&r.class_names[i]))
    })
}

/// For slots and steps: how many ends of feature `i`'s length break out through the stock
/// (2 through, 1 or 0 blind), with `*known` true; `*known` false and `*open_ends` 0 when the
/// report does not say.
///
/// # Safety
/// `report` is NULL or a live report; `open_ends` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_open_ends(
    report: *const st_report,
    i: usize,
    open_ends: *mut u32,
    known: *mut bool,
) -> st_status {
    ffi_guard!("st_report_feature_open_ends", [report, open_ends, known], {
        let f = unsafe { &*report }.feature("st_report_feature_open_ends", i)?;
        unsafe {
            *open_ends = f.open_ends.map_or(0, u32::from);
            *known = f.open_ends.is_some();
        }
        Ok(st_status::ST_OK)
    })
}

/// Feature `i`'s hole measures (report-v1 `hole`, on the innermost hole of a compound hole):
/// its type, how it ends, its own diameter and its depth from its host (in the report's
/// units), with `*known` true; `*known` false, the enums at their first value and the numbers
/// 0 for a feature that is no hole.
///
/// # Safety
/// `report` is NULL or a live report; the out pointers are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_hole(
    report: *const st_report,
    i: usize,
    hole_type: *mut st_hole_type,
    bottom: *mut st_hole_bottom,
    diameter: *mut f64,
    depth: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!(
        "st_report_feature_hole",
        [report, hole_type, bottom, diameter, depth, known],
        {
            let f = unsafe { &*report }.feature("st_report_feature_hole", i)?;
            let h = f.hole.as_ref();
            let t = match h.map(|h| h.hole_type) {
                None | Some(HoleType::Simple) => st_hole_type::ST_HOLE_SIMPLE,
                Some(HoleType::Counterbore) => st_hole_type::ST_HOLE_COUNTERBORE,
                Some(HoleType::Countersink) => st_hole_type::ST_HOLE_COUNTERSINK,
                Some(HoleType::Counterdrill) => st_hole_type::ST_HOLE_COUNTERDRILL,
            };
            let b = match h.map(|h| h.bottom) {
                None | Some(HoleBottom::Flat) => st_hole_bottom::ST_BOTTOM_FLAT,
                Some(HoleBottom::Cone) => st_hole_bottom::ST_BOTTOM_CONE,
                Some(HoleBottom::Through) => st_hole_bottom::ST_BOTTOM_THROUGH,
            };
            unsafe {
                *hole_type = t;
                *bottom = b;
                *diameter = h.map_or(0.0, |h| h.diameter);
                *depth = h.map_or(0.0, |h| h.depth);
                *known = h.is_some();
            }
            Ok(st_status::ST_OK)
        }
    )
}

/// The report's name of feature `i`'s hole type ("simple", "counterbore", "countersink",
/// "counterdrill"), owned by the report; NULL for a feature that is no hole, or when `i` is
/// out of range (then with a last error).
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_hole_type_name(
    report: *const st_report,
    i: usize,
) -> *const c_char {
    ffi_guard!("st_report_feature_hole_type_name", [report], {
        let r = unsafe { &*report };
        r.feature("st_report_feature_hole_type_name", i)?;
        Ok(opt_ptr(&r.hole_type_names[i]))
    })
}

/// The included angle of feature `i`'s drill point, in degrees, with `*known` true; `*known`
/// false and `*degrees` 0 when the report gives none (no hole, or no cone bottom).
///
/// # Safety
/// `report` is NULL or a live report; `degrees` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_hole_tip_angle(
    report: *const st_report,
    i: usize,
    degrees: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!(
        "st_report_feature_hole_tip_angle",
        [report, degrees, known],
        {
            let f = unsafe { &*report }.feature("st_report_feature_hole_tip_angle", i)?;
            let a = f.hole.as_ref().and_then(|h| h.tip_angle_deg);
            unsafe {
                *degrees = a.unwrap_or(0.0);
                *known = a.is_some();
            }
            Ok(st_status::ST_OK)
        }
    )
}

/// The counterbore (or counterdrill) that feature `i`'s hole lies under: its diameter and its
/// depth below the host, in the report's units, with `*known` true; `*known` false and both 0
/// when there is none.
///
/// # Safety
/// `report` is NULL or a live report; `diameter`, `depth` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_hole_counterbore(
    report: *const st_report,
    i: usize,
    diameter: *mut f64,
    depth: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!(
        "st_report_feature_hole_counterbore",
        [report, diameter, depth, known],
        {
            let f = unsafe { &*report }.feature("st_report_feature_hole_counterbore", i)?;
            let c = f.hole.as_ref().and_then(|h| h.counterbore);
            unsafe {
                *diameter = c.map_or(0.0, |c| c.diameter);
                *depth = c.map_or(0.0, |c| c.depth);
                *known = c.is_some();
            }
            Ok(st_status::ST_OK)
        }
    )
}

/// Feature `i`'s countersink: its diameter at the host (report's units) and its included
/// angle (degrees, 90 for a 45-degree chamfer), with `*known` true; `*known` false and both 0
/// when there is none.
///
/// # Safety
/// `report` is NULL or a live report; `diameter`, `angle_deg` and `known` are NULL or
/// writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_hole_countersink(
    report: *const st_report,
    i: usize,
    diameter: *mut f64,
    angle_deg: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!(
        "st_report_feature_hole_countersink",
        [report, diameter, angle_deg, known],
        {
            let f = unsafe { &*report }.feature("st_report_feature_hole_countersink", i)?;
            let c = f.hole.as_ref().and_then(|h| h.countersink);
            unsafe {
                *diameter = c.map_or(0.0, |c| c.diameter);
                *angle_deg = c.map_or(0.0, |c| c.angle_deg);
                *known = c.is_some();
            }
            Ok(st_status::ST_OK)
        }
    )
}

/// The standard size feature `i`'s hole matches within the mesh's measuring error, in words
/// ("M6 clearance (medium)", "M8 tap drill"), owned by the report; NULL when it matches none,
/// is no hole, or `i` is out of range (then with a last error).
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_hole_standard(
    report: *const st_report,
    i: usize,
) -> *const c_char {
    ffi_guard!("st_report_feature_hole_standard", [report], {
        let r = unsafe { &*report };
        r.feature("st_report_feature_hole_standard", i)?;
        Ok(opt_ptr(&r.hole_standards[i]))
    })
}

/// For the kinds chamfer and fillet: the edge treatment's size (chamfer leg or fillet radius)
/// and its length along the edge, in the report's units, and the angle between the two faces
/// it joins, in degrees, with `*known` true; `*known` false and all 0 for other features.
///
/// # Safety
/// `report` is NULL or a live report; the out pointers are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_edge_blend(
    report: *const st_report,
    i: usize,
    size: *mut f64,
    length: *mut f64,
    angle_deg: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!(
        "st_report_feature_edge_blend",
        [report, size, length, angle_deg, known],
        {
            let f = unsafe { &*report }.feature("st_report_feature_edge_blend", i)?;
            let b = f.blend;
            unsafe {
                *size = b.map_or(0.0, |b| b.size);
                *length = b.map_or(0.0, |b| b.length);
                *angle_deg = b.map_or(0.0, |b| b.angle_deg);
                *known = b.is_some();
            }
            Ok(st_status::ST_OK)
        }
    )
}

/// Number of feature `i`'s input triangles in `role` (an [`st_triangle_role`] value); 0 also
/// when the report gives no triangles for it.
///
/// # Safety
/// `report` is NULL or a live report; `n` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_triangle_count(
    report: *const st_report,
    i: usize,
    role: i32,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_feature_triangle_count", [report, n], {
        let t = unsafe { &*report }.triangles_of("st_report_feature_triangle_count", i, role)?;
        unsafe { *n = t.map_or(0, <[u32]>::len) };
        Ok(st_status::ST_OK)
    })
}

/// Feature `i`'s input triangles in `role` (an [`st_triangle_role`] value), ascending indices
/// in the input's triangle order: writes the array (owned by the report) to `*triangles` and
/// its length to `*n`. `*triangles` is NULL (and `*n` 0) when the report gives no triangles
/// for the feature, non-NULL when it does, even for an empty role.
///
/// # Safety
/// `report` is NULL or a live report; `triangles` and `n` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_feature_triangles(
    report: *const st_report,
    i: usize,
    role: i32,
    triangles: *mut *const u32,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_feature_triangles", [report, triangles, n], {
        let t = unsafe { &*report }.triangles_of("st_report_feature_triangles", i, role)?;
        unsafe {
            *triangles = t.map_or(std::ptr::null(), <[u32]>::as_ptr);
            *n = t.map_or(0, <[u32]>::len);
        }
        Ok(st_status::ST_OK)
    })
}

/// The stock the features are cut from or stand on (report-v1 `base`): its kind, its unit
/// direction (extrusion direction or turning axis) written to `direction[0..3]`, and its
/// extent along it (report's units), with `*known` true; `*known` false, `ST_BASE_OTHER`,
/// direction and height 0 when the report has no base.
///
/// # Safety
/// `report` is NULL or a live report; `direction` is NULL or writable for 3 doubles; `kind`,
/// `height` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_base(
    report: *const st_report,
    kind: *mut st_base_kind,
    direction: *mut f64,
    height: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!(
        "st_report_base",
        [report, kind, direction, height, known],
        {
            let b = unsafe { &*report }.report.base.as_ref();
            let k = match b.map(|b| b.kind) {
                Some(BaseKind::Extrusion) => st_base_kind::ST_BASE_EXTRUSION,
                Some(BaseKind::Revolution) => st_base_kind::ST_BASE_REVOLUTION,
                None | Some(BaseKind::Other) => st_base_kind::ST_BASE_OTHER,
            };
            let d = b.map_or([0.0; 3], |b| b.direction);
            unsafe {
                *kind = k;
                std::ptr::copy_nonoverlapping(d.as_ptr(), direction, 3);
                *height = b.map_or(0.0, |b| b.height);
                *known = b.is_some();
            }
            Ok(st_status::ST_OK)
        }
    )
}

/// The report's name of the base's kind ("extrusion", "revolution", "other"), owned by the
/// report; NULL when the report has no base.
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_base_kind_name(report: *const st_report) -> *const c_char {
    ffi_guard!("st_report_base_kind_name", [report], {
        Ok(opt_ptr(&unsafe { &*report }.base_kind_name))
    })
}

/// Shape of the base's cross-section normal to its direction ("rectangle", "circle", ...,
/// as for features), owned by the report; NULL when the report has no base.
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_base_shape(report: *const st_report) -> *const c_char {
    ffi_guard!("st_report_base_shape", [report], {
        Ok(opt_ptr(&unsafe { &*report }.base_shape))
    })
}

/// Area of the base's cross-section (the features filled back in), in squared report units,
/// with `*known` true; `*known` false and `*area` 0 when the report has no base.
///
/// # Safety
/// `report` is NULL or a live report; `area` and `known` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_base_area(
    report: *const st_report,
    area: *mut f64,
    known: *mut bool,
) -> st_status {
    ffi_guard!("st_report_base_area", [report, area, known], {
        let b = unsafe { &*report }.report.base.as_ref();
        unsafe {
            *area = b.map_or(0.0, |b| b.cross_section.area);
            *known = b.is_some();
        }
        Ok(st_status::ST_OK)
    })
}

/// Number of the base's input triangles in `role` (an [`st_base_role`] value); 0 also when
/// the report has no base.
///
/// # Safety
/// `report` is NULL or a live report; `n` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_base_triangle_count(
    report: *const st_report,
    role: i32,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_base_triangle_count", [report, n], {
        let t = unsafe { &*report }.base_triangles_of("st_report_base_triangle_count", role)?;
        unsafe { *n = t.map_or(0, <[u32]>::len) };
        Ok(st_status::ST_OK)
    })
}

/// The base's input triangles in `role` (an [`st_base_role`] value), ascending: writes the
/// array (owned by the report) to `*triangles` and its length to `*n`; `*triangles` NULL and
/// `*n` 0 when the report has no base.
///
/// # Safety
/// `report` is NULL or a live report; `triangles` and `n` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_base_triangles(
    report: *const st_report,
    role: i32,
    triangles: *mut *const u32,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_base_triangles", [report, triangles, n], {
        let t = unsafe { &*report }.base_triangles_of("st_report_base_triangles", role)?;
        unsafe {
            *triangles = t.map_or(std::ptr::null(), <[u32]>::as_ptr);
            *n = t.map_or(0, <[u32]>::len);
        }
        Ok(st_status::ST_OK)
    })
}

/// Number of patterns of repeating features (report-v1 `patterns`; 0 when none).
///
/// # Safety
/// `report` is NULL or a live report; `n` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_pattern_count(
    report: *const st_report,
    n: *mut usize,
) -> st_status {
    ffi_guard!("st_report_pattern_count", [report, n], {
        unsafe { *n = (*report).report.patterns.len() };
        Ok(st_status::ST_OK)
    })
}

/// Kind of pattern `k` (below [`st_report_pattern_count`]): "linear" or "polar", owned by the
/// report; NULL when `k` is out of range.
///
/// # Safety
/// `report` is NULL or a live report.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_pattern_kind(
    report: *const st_report,
    k: usize,
) -> *const c_char {
    ffi_guard!("st_report_pattern_kind", [report], {
        let r = unsafe { &*report };
        r.pattern("st_report_pattern_kind", k)?;
        Ok(r.pattern_kinds[k].as_ptr())
    })
}

/// Pattern `k`'s member feature ids, in order along the line or around the circle: writes the
/// array (owned by the report) to `*features`, its length to `*n`, and the report's `count`
/// of the pattern to `*count`.
///
/// # Safety
/// `report` is NULL or a live report; `features`, `n` and `count` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn st_report_pattern_features(
    report: *const st_report,
    k: usize,
    features: *mut *const usize,
    n: *mut usize,
    count: *mut usize,
) -> st_status {
    ffi_guard!(
        "st_report_pattern_features",
        [report, features, n, count],
        {
            let p = unsafe { &*report }.pattern("st_report_pattern_features", k)?;
            unsafe {
                *features = p.features.as_ptr();
                *n = p.features.len();
                *count = p.count;
            }
            Ok(st_status::ST_OK)
        }
    )
}

#[cfg(test)]
mod tests {
    //! The accessors of report-v1's optional machining fields, on a report that sets every one
    //! of them (the recognizer does not fill them all yet, so the fixtures cannot show them) and
    //! on one that sets none.
    use super::*;
    use std::ffi::CStr;
    use std::ptr;

    /// A two-feature report (`tests/data/report_machining.json`, which the C++ wrapper's test
    /// reads too): a counterbored, countersunk hole (feature 0) and an edge chamfer (feature 1),
    /// a base and a pattern; every number distinct so that a swapped out pointer shows.
    const FULL: &str = include_str!("../../tests/data/report_machining.json");

    fn report(json: &str) -> st_report {
        st_report::new(serde_json::from_str(json).expect("the test report reads")).unwrap()
    }

    fn text(p: *const c_char) -> Option<String> {
        (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string())
    }

    fn list<T: Copy>(p: *const T, n: usize) -> Option<Vec<T>> {
        (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts(p, n) }.to_vec())
    }

    /// The report of [`FULL`] without any of the optional machining fields.
    fn bare() -> st_report {
        let mut v: serde_json::Value = serde_json::from_str(FULL).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("base");
        o.remove("patterns");
        for f in o["features"].as_array_mut().unwrap() {
            let f = f.as_object_mut().unwrap();
            for k in ["class", "open_ends", "hole", "blend", "triangles"] {
                f.remove(k);
            }
        }
        report(&v.to_string())
    }

    #[test]
    fn kinds_and_classes_come_as_enums_and_names() {
        let r = report(FULL);
        let r = &r as *const st_report;
        unsafe {
            let mut kind = st_feature_kind::ST_FEATURE_OTHER;
            assert_eq!(st_report_feature_kind(r, 1, &mut kind), st_status::ST_OK);
            assert_eq!(kind, st_feature_kind::ST_FEATURE_CHAMFER);
            assert_eq!(text(st_report_feature_kind_name(r, 1)).unwrap(), "chamfer");
            let (mut class, mut known) = (st_feature_class::ST_CLASS_OTHER, false);
            assert_eq!(
                st_report_feature_class(r, 0, &mut class, &mut known),
                st_status::ST_OK
            );
            assert_eq!((class, known), (st_feature_class::ST_CLASS_HOLE, true));
            assert_eq!(text(st_report_feature_class_name(r, 0)).unwrap(), "hole");
            assert_eq!(
                st_report_feature_class(r, 1, &mut class, &mut known),
                st_status::ST_OK
            );
            assert_eq!((class, known), (st_feature_class::ST_CLASS_SLOT, true));
            assert_eq!(text(st_report_feature_class_name(r, 1)).unwrap(), "slot");
            let (mut ends, mut known) = (u32::MAX, false);
            assert_eq!(
                st_report_feature_open_ends(r, 1, &mut ends, &mut known),
                st_status::ST_OK
            );
            assert_eq!((ends, known), (2, true));
            assert_eq!(
                st_report_feature_open_ends(r, 0, &mut ends, &mut known),
                st_status::ST_OK
            );
            assert_eq!((ends, known), (0, false));
            assert!(st_report_feature_class_name(r, 2).is_null());
            assert_eq!(
                st_report_feature_class(r, 2, &mut class, &mut known),
                st_status::ST_ERR_INVALID_ARGUMENT
            );
        }
    }

    /// Every class maps to the C enum value of the same name, and the enum's numbers are
    /// report-v1's order (`FeatureClass::ALL`), which the header promises to keep.
    #[test]
    fn every_class_has_its_own_c_value_in_the_order_of_the_spec() {
        for (n, c) in FeatureClass::ALL.into_iter().enumerate() {
            let json = FULL.replace(
                r#""class": "hole""#,
                &format!(r#""class": "{}""#, c.as_str()),
            );
            let r = report(&json);
            let (mut class, mut known) = (st_feature_class::ST_CLASS_OTHER, false);
            unsafe {
                assert_eq!(
                    st_report_feature_class(&r, 0, &mut class, &mut known),
                    st_status::ST_OK
                );
                assert_eq!(
                    text(st_report_feature_class_name(&r, 0)).unwrap(),
                    c.as_str()
                );
            }
            assert!(known);
            assert_eq!(class as usize, n, "{c:?}");
            assert_eq!(
                format!("{class:?}"),
                format!("ST_CLASS_{}", c.as_str().to_uppercase())
            );
        }
    }

    #[test]
    fn a_hole_gives_its_type_bottom_measures_counterbore_countersink_and_standard() {
        let r = report(FULL);
        let r = &r as *const st_report;
        unsafe {
            let (mut t, mut b) = (st_hole_type::ST_HOLE_SIMPLE, st_hole_bottom::ST_BOTTOM_FLAT);
            let (mut d, mut h, mut known) = (f64::NAN, f64::NAN, false);
            assert_eq!(
                st_report_feature_hole(r, 0, &mut t, &mut b, &mut d, &mut h, &mut known),
                st_status::ST_OK
            );
            assert_eq!(
                (t, b, d, h, known),
                (
                    st_hole_type::ST_HOLE_COUNTERSINK,
                    st_hole_bottom::ST_BOTTOM_CONE,
                    6.6,
                    20.0,
                    true
                )
            );
            assert_eq!(
                text(st_report_feature_hole_type_name(r, 0)).unwrap(),
                "countersink"
            );
            assert_eq!(
                st_report_feature_hole_tip_angle(r, 0, &mut d, &mut known),
                st_status::ST_OK
            );
            assert_eq!((d, known), (118.0, true));
            assert_eq!(
                st_report_feature_hole_counterbore(r, 0, &mut d, &mut h, &mut known),
                st_status::ST_OK
            );
            assert_eq!((d, h, known), (11.0, 6.5, true));
            assert_eq!(
                st_report_feature_hole_countersink(r, 0, &mut d, &mut h, &mut known),
                st_status::ST_OK
            );
            assert_eq!((d, h, known), (13.2, 90.0, true));
            assert_eq!(
                text(st_report_feature_hole_standard(r, 0)).unwrap(),
                "M6 clearance (medium)"
            );
            // Feature 1 is no hole.
            assert_eq!(
                st_report_feature_hole(r, 1, &mut t, &mut b, &mut d, &mut h, &mut known),
                st_status::ST_OK
            );
            assert_eq!((d, h, known), (0.0, 0.0, false));
            assert!(st_report_feature_hole_type_name(r, 1).is_null());
            assert!(st_report_feature_hole_standard(r, 1).is_null());
            assert_eq!(
                st_report_feature_hole_counterbore(r, 1, &mut d, &mut h, &mut known),
                st_status::ST_OK
            );
            assert!(!known);
        }
    }

    /// Every hole type and bottom of the report maps to its C value and name.
    #[test]
    fn every_hole_type_and_bottom_has_its_c_value() {
        for (name, want) in [
            ("simple", st_hole_type::ST_HOLE_SIMPLE),
            ("counterbore", st_hole_type::ST_HOLE_COUNTERBORE),
            ("countersink", st_hole_type::ST_HOLE_COUNTERSINK),
            ("counterdrill", st_hole_type::ST_HOLE_COUNTERDRILL),
        ] {
            for (bottom, want_b) in [
                ("flat", st_hole_bottom::ST_BOTTOM_FLAT),
                ("cone", st_hole_bottom::ST_BOTTOM_CONE),
                ("through", st_hole_bottom::ST_BOTTOM_THROUGH),
            ] {
                let json = FULL
                    .replace(r#""type": "countersink""#, &format!(r#""type": "{name}""#))
                    .replace(r#""bottom": "cone""#, &format!(r#""bottom": "{bottom}""#));
                let r = report(&json);
                let (mut t, mut b) = (st_hole_type::ST_HOLE_SIMPLE, st_hole_bottom::ST_BOTTOM_FLAT);
                let (mut d, mut h, mut known) = (0.0, 0.0, false);
                unsafe {
                    assert_eq!(
                        st_report_feature_hole(&r, 0, &mut t, &mut b, &mut d, &mut h, &mut known),
                        st_status::ST_OK
                    );
                    assert_eq!(text(st_report_feature_hole_type_name(&r, 0)).unwrap(), name);
                }
                assert_eq!((t, b, known), (want, want_b, true));
            }
        }
    }

    #[test]
    fn an_edge_blend_and_triangles_by_role() {
        let r = report(FULL);
        let r = &r as *const st_report;
        unsafe {
            let (mut s, mut l, mut a, mut known) = (f64::NAN, f64::NAN, f64::NAN, false);
            assert_eq!(
                st_report_feature_edge_blend(r, 1, &mut s, &mut l, &mut a, &mut known),
                st_status::ST_OK
            );
            assert_eq!((s, l, a, known), (1.5, 40.0, 90.0, true));
            assert_eq!(
                st_report_feature_edge_blend(r, 0, &mut s, &mut l, &mut a, &mut known),
                st_status::ST_OK
            );
            assert_eq!((s, l, a, known), (0.0, 0.0, 0.0, false));
            let want: [&[u32]; 4] = [&[1, 4, 5], &[], &[7], &[8, 9]];
            for (role, want) in [
                st_triangle_role::ST_ROLE_WALL,
                st_triangle_role::ST_ROLE_FLOOR,
                st_triangle_role::ST_ROLE_CAP,
                st_triangle_role::ST_ROLE_BLEND,
            ]
            .into_iter()
            .zip(want)
            {
                let (mut p, mut n) = (ptr::null(), usize::MAX);
                assert_eq!(
                    st_report_feature_triangles(r, 0, role as i32, &mut p, &mut n),
                    st_status::ST_OK
                );
                // Reported, so never NULL, even for the empty floor.
                assert_eq!(list(p, n).unwrap(), want, "{role:?}");
                let mut count = usize::MAX;
                assert_eq!(
                    st_report_feature_triangle_count(r, 0, role as i32, &mut count),
                    st_status::ST_OK
                );
                assert_eq!(count, want.len());
                // Feature 1 has no triangles: NULL, 0.
                assert_eq!(
                    st_report_feature_triangles(r, 1, role as i32, &mut p, &mut n),
                    st_status::ST_OK
                );
                assert_eq!((p, n), (ptr::null(), 0));
            }
            let (mut p, mut n) = (ptr::null(), 0);
            assert_eq!(
                st_report_feature_triangles(r, 0, 4, &mut p, &mut n),
                st_status::ST_ERR_INVALID_ARGUMENT
            );
            let message = text(crate::ffi::st_last_error()).unwrap();
            assert!(
                message.contains("4 is not an st_triangle_role"),
                "{message}"
            );
        }
    }

    #[test]
    fn the_base_and_the_patterns() {
        let r = report(FULL);
        let r = &r as *const st_report;
        unsafe {
            let mut kind = st_base_kind::ST_BASE_OTHER;
            let (mut d, mut h, mut known) = ([f64::NAN; 3], f64::NAN, false);
            assert_eq!(
                st_report_base(r, &mut kind, d.as_mut_ptr(), &mut h, &mut known),
                st_status::ST_OK
            );
            assert_eq!(
                (kind, d, h, known),
                (st_base_kind::ST_BASE_EXTRUSION, [0.0, 0.0, 1.0], 30.0, true)
            );
            assert_eq!(text(st_report_base_kind_name(r)).unwrap(), "extrusion");
            assert_eq!(text(st_report_base_shape(r)).unwrap(), "rectangle");
            assert_eq!(st_report_base_area(r, &mut h, &mut known), st_status::ST_OK);
            assert_eq!((h, known), (1200.0, true));
            for (role, want) in [
                (st_base_role::ST_BASE_SIDE, [0u32, 2, 3]),
                (st_base_role::ST_BASE_END, [6, 10, 11]),
            ] {
                let (mut p, mut n) = (ptr::null(), 0);
                assert_eq!(
                    st_report_base_triangles(r, role as i32, &mut p, &mut n),
                    st_status::ST_OK
                );
                assert_eq!(list(p, n).unwrap(), want);
                let mut count = 0;
                assert_eq!(
                    st_report_base_triangle_count(r, role as i32, &mut count),
                    st_status::ST_OK
                );
                assert_eq!(count, 3);
            }
            let (mut p, mut n) = (ptr::null(), 0);
            assert_eq!(
                st_report_base_triangles(r, 2, &mut p, &mut n),
                st_status::ST_ERR_INVALID_ARGUMENT
            );
            let mut n = 0;
            assert_eq!(st_report_pattern_count(r, &mut n), st_status::ST_OK);
            assert_eq!(n, 1);
            assert_eq!(text(st_report_pattern_kind(r, 0)).unwrap(), "polar");
            let (mut p, mut count) = (ptr::null(), 0);
            assert_eq!(
                st_report_pattern_features(r, 0, &mut p, &mut n, &mut count),
                st_status::ST_OK
            );
            assert_eq!((list(p, n).unwrap(), count), (vec![1, 0], 2));
            assert!(st_report_pattern_kind(r, 1).is_null());
            assert_eq!(
                st_report_pattern_features(r, 1, &mut p, &mut n, &mut count),
                st_status::ST_ERR_INVALID_ARGUMENT
            );
        }
    }

    /// A report read back from its JSON is the report that wrote it; what is no report is
    /// refused with a message.
    #[test]
    fn a_report_reads_back_from_its_json() {
        let r = report(FULL);
        let mut back = ptr::null_mut();
        unsafe {
            assert_eq!(
                st_report_from_json(st_report_json(&r), &mut back),
                st_status::ST_OK
            );
            assert_eq!((*back).report, r.report);
            assert_eq!(CStr::from_ptr(st_report_json(back)), r.json.as_c_str());
            st_report_free(back);
            let mut out = ptr::dangling_mut();
            let bad = c"{\"schema\": \"shape-terra/report/v1\"}";
            assert_eq!(
                st_report_from_json(bad.as_ptr(), &mut out),
                st_status::ST_ERR_PARSE
            );
            assert!(out.is_null());
            let message = text(crate::ffi::st_last_error()).unwrap();
            assert!(message.contains("not a report-v1 document"), "{message}");
            let huge = FULL.replace(r#""vertices": 10,"#, r#""vertices": 18446744073709551615,"#);
            let huge = CString::new(huge).unwrap();
            assert_eq!(
                st_report_from_json(huge.as_ptr(), &mut out),
                st_status::ST_ERR_INVALID_ARGUMENT
            );
            assert!(out.is_null());
        }
    }

    /// Without the optional fields every accessor answers "absent", with status `ST_OK`.
    #[test]
    fn absent_fields_read_as_absent_not_as_failures() {
        let r = bare();
        let r = &r as *const st_report;
        unsafe {
            for i in 0..2 {
                let (mut class, mut known) = (st_feature_class::ST_CLASS_HOLE, true);
                assert_eq!(
                    st_report_feature_class(r, i, &mut class, &mut known),
                    st_status::ST_OK
                );
                assert_eq!((class, known), (st_feature_class::ST_CLASS_OTHER, false));
                assert!(st_report_feature_class_name(r, i).is_null());
                let (mut ends, mut known) = (7, true);
                assert_eq!(
                    st_report_feature_open_ends(r, i, &mut ends, &mut known),
                    st_status::ST_OK
                );
                assert_eq!((ends, known), (0, false));
                let (mut t, mut b) = (
                    st_hole_type::ST_HOLE_COUNTERDRILL,
                    st_hole_bottom::ST_BOTTOM_THROUGH,
                );
                let (mut d, mut h, mut known) = (1.0, 1.0, true);
                assert_eq!(
                    st_report_feature_hole(r, i, &mut t, &mut b, &mut d, &mut h, &mut known),
                    st_status::ST_OK
                );
                assert_eq!(
                    (t, b, d, h, known),
                    (
                        st_hole_type::ST_HOLE_SIMPLE,
                        st_hole_bottom::ST_BOTTOM_FLAT,
                        0.0,
                        0.0,
                        false
                    )
                );
                let mut a = 1.0;
                for get in [
                    st_report_feature_hole_counterbore,
                    st_report_feature_hole_countersink,
                ] {
                    known = true;
                    assert_eq!(get(r, i, &mut d, &mut h, &mut known), st_status::ST_OK);
                    assert!(!known);
                }
                known = true;
                assert_eq!(
                    st_report_feature_hole_tip_angle(r, i, &mut d, &mut known),
                    st_status::ST_OK
                );
                assert!(!known);
                known = true;
                assert_eq!(
                    st_report_feature_edge_blend(r, i, &mut d, &mut h, &mut a, &mut known),
                    st_status::ST_OK
                );
                assert!(!known);
                for role in 0..4 {
                    let (mut p, mut n) = (ptr::dangling(), 9);
                    assert_eq!(
                        st_report_feature_triangles(r, i, role, &mut p, &mut n),
                        st_status::ST_OK
                    );
                    assert_eq!((p, n), (ptr::null(), 0));
                }
            }
            let mut kind = st_base_kind::ST_BASE_EXTRUSION;
            let (mut d, mut h, mut known) = ([1.0; 3], 1.0, true);
            assert_eq!(
                st_report_base(r, &mut kind, d.as_mut_ptr(), &mut h, &mut known),
                st_status::ST_OK
            );
            assert_eq!(
                (kind, d, h, known),
                (st_base_kind::ST_BASE_OTHER, [0.0; 3], 0.0, false)
            );
            assert!(st_report_base_kind_name(r).is_null());
            assert!(st_report_base_shape(r).is_null());
            let (mut p, mut n) = (ptr::dangling(), 9);
            assert_eq!(
                st_report_base_triangles(r, 1, &mut p, &mut n),
                st_status::ST_OK
            );
            assert_eq!((p, n), (ptr::null(), 0));
            assert_eq!(st_report_pattern_count(r, &mut n), st_status::ST_OK);
            assert_eq!(n, 0);
        }
    }
}
