//! `st_report`: the report as report-v1 JSON and through typed accessors, so a host needs no
//! JSON parser.

use super::{Failure, ffi_guard, st_status};
use crate::report::{Feature, Report};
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
/// as `ST_FEATURE_OTHER`, with their name from [`st_report_feature_kind_name`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum st_feature_kind {
    /// Material added on a host face: boss, pad, rib.
    ST_FEATURE_PROTRUSION = 0,
    /// Material removed: pocket, blind or through hole, slot.
    ST_FEATURE_POCKET = 1,
    /// A kind added after this header.
    ST_FEATURE_OTHER = 2,
}

fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl st_report {
    pub(crate) fn new(report: Report) -> Result<Self, Failure> {
        let n = report.input.vertices;
        let mut labels = vec![-1i32; n];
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
        let k = match f.kind.as_str() {
            "protrusion" => st_feature_kind::ST_FEATURE_PROTRUSION,
            "pocket" => st_feature_kind::ST_FEATURE_POCKET,
            _ => st_feature_kind::ST_FEATURE_OTHER,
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
